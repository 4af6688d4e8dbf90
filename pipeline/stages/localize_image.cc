#include "pipeline/stages/localize_image.h"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/core/errors.h"
#include "pipeline/features/corners.h"
#include "pipeline/features/frame_features.h"
#include "pipeline/stages/track_outputs.h"

namespace vismap {

namespace {

// The image at `path` as the map's `camera` saw it: grey, the calibrated size.
cv::Mat ReadImageFor(const std::string& path, const PinholeCamera& camera, const char* which) {
  if (!std::filesystem::is_regular_file(path)) ThrowInputError(path, 0, "no such image file");
  const cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (grey.empty()) ThrowInputError(path, 0, "cannot read the image");
  if (grey.cols != camera.width || grey.rows != camera.height) {
    ThrowInputError(path, 0,
                    std::to_string(grey.cols) + "x" + std::to_string(grey.rows) + " pixels, the map's " +
                        which + " camera is " + std::to_string(camera.width) + "x" +
                        std::to_string(camera.height));
  }
  return grey;
}

// Corners and their SURF rows (as the variant's keyframes: corners + SURF at corner_surf_scale).
void Describe(const cv::Mat& grey, const Variant& variant, std::vector<Eigen::Vector2d>* pixels,
              cv::Mat* rows) {
  const double scale = variant.features.corner_surf_scale > 0 ? variant.features.corner_surf_scale : 2.0;
  const std::vector<features::Corner> corners = features::DetectCorners(grey, variant.features.corners);
  *rows = features::DescribeCornersWithSurf(grey, corners, scale);
  pixels->clear();
  for (const features::Corner& c : corners) pixels->emplace_back(c.x, c.y);
  if (rows->rows != static_cast<int>(pixels->size())) pixels->clear(), *rows = cv::Mat();
}

}  // namespace

LocalizeImageResult LocalizeImage(const LocalizeImageInputs& in) {
  LocalizeImageResult out;
  const std::string map_path = in.run_dir + "/local_ba/map.bin";
  if (!std::filesystem::exists(map_path)) ThrowInputError(map_path, 0, "no map (track the run first)");
  const frontend::Map map = ReadMapBinary(map_path);
  if (map.keyframes().empty()) ThrowInputError(map_path, 0, "the map has no keyframes");
  const cv::Mat left = ReadImageFor(in.left_image, map.rig().left, "left");
  const cv::Mat right =
      in.right_image.empty() ? cv::Mat() : ReadImageFor(in.right_image, map.rig().right, "right");
  std::string vocabulary = in.vocabulary_file;
  if (vocabulary.empty() && std::filesystem::exists(in.run_dir + "/loop_candidates/vocabulary.bin")) {
    vocabulary = in.run_dir + "/loop_candidates/vocabulary.bin";
  }
  loop::VocabularyTree tree;
  if (!vocabulary.empty()) {
    tree = loop::VocabularyTree::Load(vocabulary);
    out.vocabulary_source = vocabulary;
  } else {
    bool has_descriptors = false;
    for (const auto& [id, kf] : map.keyframes()) has_descriptors |= !kf.features[0].descriptors.empty();
    if (!has_descriptors) ThrowInputError(map_path, 0, "the keyframes carry no SURF descriptors");
    tree = loop::TrainOnKeyframes(map, in.variant.loops.tree);
    out.vocabulary_source = "trained on the map's keyframes";
  }
  std::vector<Eigen::Vector2d> pixels;
  cv::Mat rows;
  Describe(left, in.variant, &pixels, &rows);
  if (rows.cols != 0 && rows.cols != tree.dims()) {
    ThrowInputError(vocabulary, 0, "vocabulary of " + std::to_string(tree.dims()) + "-d descriptors");
  }
  std::vector<float> descriptors;
  if (rows.rows > 0)
    descriptors.assign(rows.ptr<float>(0), rows.ptr<float>(0) + static_cast<size_t>(rows.rows) * rows.cols);
  loop::KeyframeDatabase database(&tree);
  loop::BuildKeyframeDatabase(tree, map, &database);
  out.relocalization =
      loop::Relocalize(tree, database, map, loop::MakeQueryImage(tree, pixels, descriptors), in.options);
  if (out.relocalization.localized)
    out.keyframe_frame_index = map.keyframe(out.relocalization.keyframe).frame_index;
  if (out.relocalization.localized && !right.empty()) {
    std::vector<Eigen::Vector2d> right_pixels;
    cv::Mat right_rows;
    Describe(right, in.variant, &right_pixels, &right_rows);
    out.stereo_checked = true;
    out.stereo = loop::CheckPoseWithStereo(map.rig(), pixels, right_pixels, rows, right_rows, map,
                                           out.relocalization, in.variant.track.map_points, in.stereo_check);
  }
  return out;
}

}  // namespace vismap
