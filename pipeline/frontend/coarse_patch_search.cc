#include "pipeline/frontend/coarse_patch_search.h"

#include <cmath>
#include <limits>

#include "pipeline/core/errors.h"
#include "pipeline/features/patch.h"
#include "pipeline/frontend/pose_refinement.h"

namespace vismap::frontend {

namespace {

// Level-0 pixel -> integer pixel at `level` (the inverse of corners.h's (v + 0.5) 2^level - 0.5).
cv::Point ToLevel(const Eigen::Vector2d& pixel, int level) {
  const double s = std::ldexp(1.0, -level);
  return {static_cast<int>(std::lround((pixel.x() + 0.5) * s - 0.5)),
          static_cast<int>(std::lround((pixel.y() + 0.5) * s - 0.5))};
}

// The map point's stored level-0 patch as a template; false when it has none of that size.
bool LevelZeroPatch(const MapPoint& point, int size, features::Patch* patch) {
  if (point.patch.size() != static_cast<size_t>(size * size)) return false;
  patch->size = size;
  patch->values.assign(point.patch.begin(), point.patch.end());
  double sum = 0.0;
  for (float v : patch->values) sum += v;
  patch->mean = static_cast<float>(sum / patch->values.size());
  return true;
}

}  // namespace

bool CoarsePatchSearchOptions::Check(std::string* error) const {
  if (level < 0 || level > 6 || !(radius_px > 0) || patch_size < 4 || !(max_mean_zmssd > 0) ||
      !(ransac.threshold_px > 0) || ransac.iterations < 1 || ransac.min_inliers < 4) {
    *error =
        "coarse patch search: level in [0, 6], radius, threshold and RANSAC threshold > 0, patch_size >= 4, "
        "RANSAC iterations >= 1 and min_inliers >= 4";
    return false;
  }
  return true;
}

cv::Mat PyramidLevel(const cv::Mat& grey, int level) {
  const features::ImagePyramid pyramid = features::BuildPyramid(grey, level + 1);
  return pyramid.size() > level ? pyramid.levels[level] : cv::Mat();
}

CoarsePatchSearch::CoarsePatchSearch(CoarsePatchSearchOptions options) : options_(std::move(options)) {
  std::string error;
  VISMAP_CHECK(options_.Check(&error), error);
}

void CoarsePatchSearch::AddKeyframe(KeyframeId id, const cv::Mat& left_image) {
  cv::Mat level = PyramidLevel(left_image, options_.level);
  if (!level.empty()) images_[id] = level.clone();
}

bool CoarsePatchSearch::CoarsePatch(const MapPoint& point, features::Patch* patch) const {
  for (auto o = point.observations.rbegin(); o != point.observations.rend(); ++o) {
    if (o->camera != CameraSide::kLeft) continue;
    const auto image = images_.find(o->keyframe);
    if (image == images_.end()) continue;
    const cv::Point at = ToLevel(o->pixel, options_.level);
    return features::ExtractPatch(image->second, at.x, at.y, options_.patch_size, patch);
  }
  return false;
}

CoarsePatchSearch::Frame CoarsePatchSearch::PrepareFrame(const Map& map, const cv::Mat& image,
                                                          const std::vector<features::Corner>& corners) const {
  // The candidates: corners of every level (a map point made from a level-0 corner is rarely a
  // corner at level 2: on KITTI frame 1 level-2 corners alone gave 74 matches and 12 RANSAC
  // inliers of 594 points, all levels 332 and 131), by their level-0 pixels (grid, matches)
  // and their integer pixels at the coarse level (ZMSSD).
  std::vector<Eigen::Vector2d> pixels;
  std::vector<cv::Point> at_level;
  for (const features::Corner& c : corners) {
    pixels.emplace_back(c.x, c.y);
    at_level.push_back(ToLevel(pixels.back(), options_.level));
  }
  const PinholeCamera& camera = map.rig().left;
  PointGrid grid(pixels, camera.width, camera.height, 16 << options_.level);
  return Frame{PyramidLevel(image, options_.level), std::move(pixels), std::move(at_level), std::move(grid)};
}

CoarsePatchResult CoarsePatchSearch::Search(const Map& map, const std::vector<MapPointId>& ids,
                                            const cv::Mat& image,
                                            const std::vector<features::Corner>& corners,
                                            const Rigid3d& prior_cam_from_world, double border_px,
                                            double radius_px) const {
  return SearchFrame(map, ids, image, PrepareFrame(map, image, corners), prior_cam_from_world, border_px,
                     radius_px);
}

CoarsePatchResult CoarsePatchSearch::SearchFrame(const Map& map, const std::vector<MapPointId>& ids,
                                                 const cv::Mat& image, const Frame& frame,
                                                 const Rigid3d& prior_cam_from_world, double border_px,
                                                 double radius_px) const {
  const double radius = radius_px > 0 ? radius_px : options_.radius_px;
  CoarsePatchResult result;
  result.cam_from_world = prior_cam_from_world;
  const cv::Mat& level_image = frame.level_image;
  if (level_image.empty()) return result;
  const std::vector<Eigen::Vector2d>& pixels = frame.pixels;
  const std::vector<cv::Point>& at_level = frame.at_level;
  const PointGrid& grid = frame.grid;
  const PinholeCamera& camera = map.rig().left;
  // A patch at the coarse level must fit around the prediction: 2^level times the border.
  const double border = std::max(border_px, std::ldexp(0.5 * options_.patch_size + 1.0, options_.level));
  const std::vector<ProjectedPoint> projected = ProjectPoints(map, ids, prior_cam_from_world, camera, border);
  std::vector<Association> all;
  features::Patch templ, fine;
  const double max_zmssd = options_.max_mean_zmssd * options_.patch_size * options_.patch_size;
  for (const ProjectedPoint& pp : projected) {
    if (!CoarsePatch(map.point(pp.id), &templ)) continue;
    ++result.projected;
    float best = std::numeric_limits<float>::infinity();
    int best_index = -1;
    grid.ForEachNear(pp.pixel, radius, [&](int i) {
      const float d = features::ZmssdAt(level_image, templ, at_level[i].x, at_level[i].y);
      if (d < best || (d == best && i < best_index)) {
        best = d;
        best_index = i;
      }
    });
    if (best_index < 0 || !(best < max_zmssd)) continue;
    // Corners closer than a coarse pixel look alike at the coarse level: the point's own
    // level-0 patch picks among those within 2^level px of the winner (PTAM refines its coarse
    // matches to sub-pixel instead).
    if (LevelZeroPatch(map.point(pp.id), options_.patch_size, &fine)) {
      float best0 = std::numeric_limits<float>::infinity();
      int best0_index = -1;
      grid.ForEachNear(pixels[best_index], std::ldexp(1.0, options_.level), [&](int i) {
        const float d = features::ZmssdAt(image, fine, static_cast<int>(std::lround(pixels[i].x())),
                                          static_cast<int>(std::lround(pixels[i].y())));
        if (d < best0 || (d == best0 && i < best0_index)) {
          best0 = d;
          best0_index = i;
        }
      });
      if (best0_index >= 0) best_index = best0_index;
    }
    all.push_back({pp.id, pixels[best_index], best, best_index});
  }
  const std::vector<Association> matches = UniqueByFeature(all);
  result.matched = static_cast<int>(matches.size());
  std::vector<Correspondence2d3d> correspondences;
  for (const Association& a : matches)
    correspondences.push_back({map.point(a.id).position_in_world, a.pixel});
  std::vector<bool> inlier;
  Rigid3d pose = prior_cam_from_world;
  if (!CoarsePoseRansac(camera, correspondences, options_.ransac, &pose, &inlier)) return result;
  result.ok = true;
  result.cam_from_world = pose;
  for (size_t i = 0; i < matches.size(); ++i) {
    if (inlier[i]) result.matches.push_back(matches[i]);
  }
  return result;
}

CoarsePatchResult CoarsePatchSearch::SearchWithFallback(const Map& map, const std::vector<MapPointId>& ids,
                                                        const cv::Mat& image,
                                                        const std::vector<features::Corner>& corners,
                                                        const Rigid3d& prior, const Rigid3d& held,
                                                        double border_px, int enough,
                                                        double fallback_radius_px) const {
  // The retries reuse the frame's coarse image and candidate grid (one pyramid a frame).
  const Frame frame = PrepareFrame(map, image, corners);
  CoarsePatchResult best = SearchFrame(map, ids, image, frame, prior, border_px, 0.0);
  if (static_cast<int>(best.matches.size()) >= enough || !(fallback_radius_px > 0)) return best;
  const int before = static_cast<int>(best.matches.size());
  for (const auto& [from, radius] : {std::pair(held, 0.0), std::pair(prior, fallback_radius_px)}) {
    CoarsePatchResult retry = SearchFrame(map, ids, image, frame, from, border_px, radius);
    if (retry.matches.size() > best.matches.size()) best = std::move(retry);
  }
  if (static_cast<int>(best.matches.size()) > before) best.inliers_before_fallback = before;
  return best;
}

}  // namespace vismap::frontend
