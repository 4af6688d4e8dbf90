#include "pipeline/stages/localize_image.h"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/core/errors.h"
#include "pipeline/features/corners.h"
#include "pipeline/features/frame_features.h"
#include "pipeline/stages/track_outputs.h"

namespace vismap {

LocalizeImageResult LocalizeImage(const LocalizeImageInputs& in) {
  LocalizeImageResult out;
  const std::string map_path = in.run_dir + "/local_ba/map.bin";
  const cv::Mat grey = cv::imread(in.left_image, cv::IMREAD_GRAYSCALE);
  if (grey.empty()) ThrowInputError(in.left_image, 0, "cannot read the image");
  const frontend::Map map = ReadMapBinary(map_path);
  if (map.keyframes().empty()) ThrowInputError(map_path, 0, "the map has no keyframes");
  std::string vocabulary = in.vocabulary_file;
  if (vocabulary.empty() && std::filesystem::exists(in.run_dir + "/loop_candidates/vocabulary.bin")) {
    vocabulary = in.run_dir + "/loop_candidates/vocabulary.bin";
  }
  loop::VocabularyTree tree;
  if (!vocabulary.empty()) {
    tree = loop::VocabularyTree::Load(vocabulary);
    out.vocabulary_source = vocabulary;
  } else {
    std::vector<loop::TrainingDocument> documents;
    for (const auto& [id, kf] : map.keyframes()) {
      if (!kf.features[0].descriptors.empty()) documents.push_back({kf.features[0].descriptors});
    }
    if (documents.empty()) ThrowInputError(map_path, 0, "the keyframes carry no SURF descriptors");
    tree = loop::VocabularyTree::Train(documents, map.keyframes().begin()->second.features[0].descriptor_size,
                                       in.variant.loops.tree);
    out.vocabulary_source = "trained on the map's keyframes";
  }
  const double scale =
      in.variant.features.corner_surf_scale > 0 ? in.variant.features.corner_surf_scale : 2.0;
  const std::vector<features::Corner> corners = features::DetectCorners(grey, in.variant.features.corners);
  const cv::Mat rows = features::DescribeCornersWithSurf(grey, corners, scale);
  if (rows.cols != 0 && rows.cols != tree.dims()) {
    ThrowInputError(vocabulary, 0, "vocabulary of " + std::to_string(tree.dims()) + "-d descriptors");
  }
  std::vector<Eigen::Vector2d> pixels;
  for (const features::Corner& c : corners) pixels.emplace_back(c.x, c.y);
  std::vector<float> descriptors;
  if (rows.rows > 0)
    descriptors.assign(rows.ptr<float>(0), rows.ptr<float>(0) + static_cast<size_t>(rows.rows) * rows.cols);
  if (rows.rows != static_cast<int>(pixels.size())) pixels.clear(), descriptors.clear();
  loop::KeyframeDatabase database(&tree);
  loop::BuildKeyframeDatabase(tree, map, &database);
  out.relocalization =
      loop::Relocalize(tree, database, map, loop::MakeQueryImage(tree, pixels, descriptors), in.options);
  if (out.relocalization.localized)
    out.keyframe_frame_index = map.keyframe(out.relocalization.keyframe).frame_index;
  return out;
}

}  // namespace vismap
