// PTAM's coarse tracking stage for large motion, by patches only (Klein & Murray, "Parallel
// Tracking and Mapping for Small AR Workspaces", ISMAR 2007, §5.1 "Two-stage coarse-to-fine
// tracking"): map points are searched at the top level of the image pyramid, where a wide
// radius is cheap and a patch covers 2^level times more of the scene, and the pose found from
// those few, coarse matches seeds the fine search at level 0.
//
// Where the appearance comes from: a map point's 8x8 patch is stored at level 0 (map.h), too
// small to be searched at level 2. The coarse stage keeps, per keyframe, the left image at the
// coarse level (AddKeyframe) and cuts each point's coarse patch from the newest keyframe that
// observes it in the left camera, around that observation (PTAM cuts it from the source
// keyframe's pyramid level; the newest keyframe is the one closest in scale and viewpoint for
// a robot driving on, as ReobservationOptions::update_appearance argues). No warp: PTAM warps
// by the relative pose, which on a car's 1 m a frame changes the scale of a point 10 m ahead by
// 10 %, which ZMSSD at level 2 tolerates.
//
// Search (per map point projected with the prior pose inside the image): the frame's corners
// of every level within radius_px (level-0 pixels) of the prediction, each compared at its
// pixel on the coarse level; the lowest ZMSSD wins if its mean is below max_mean_zmssd. Corners
// closer than one coarse pixel look alike there, so the point's own level-0 patch then picks
// among the corners within 2^level px of the winner (PTAM refines its coarse matches to
// sub-pixel instead); the match is that corner's level-0 pixel. Each corner is claimed by one
// point. The wide window holds wrong neighbours (repetitive road texture, KITTI): P3P-RANSAC
// (coarse_pose.h, its 4 px threshold) keeps the matches that agree on one pose.
//
// Our departures from PTAM: PTAM's coarse stage refines by robust Gauss-Newton from the
// prediction; a car's 1 m a frame is outside that basin (docs/tracking.md: the unmoved prior
// refined to sigma 14 px), so RANSAC first, as the SURF coarse pass does. PTAM searches 30-60
// points and only when the motion model predicts a large motion; we search every projected
// point in every frame, which costs CPU (docs/tracking.md: +33 % track CPU on icg).
//
// API note:
//   CoarsePatchSearch coarse(options);
//   coarse.AddKeyframe(id, frame.image[0]);        // at every new keyframe (and the first)
//   CoarsePatchResult r = coarse.Search(map, ids, frame.image[0], frame.corners[0],
//                                       prior_cam_from_world, border_px);
//   if (r.ok) ... r.cam_from_world, r.matches (level-0 pixels of the matched corners)
// Deterministic: candidates in index order, ties to the lower corner index, RANSAC seeded.
#pragma once

#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "pipeline/features/corners.h"
#include "pipeline/features/patch.h"
#include "pipeline/frontend/association.h"
#include "pipeline/frontend/coarse_pose.h"
#include "pipeline/frontend/map.h"

namespace vismap::frontend {

struct CoarsePatchSearchOptions {
  int level = 2;                // pyramid level searched (0 = full resolution)
  double radius_px = 80;        // around each prediction, level-0 pixels (80 = 20 at level 2)
  int patch_size = 8;           // n x n at that level
  double max_mean_zmssd = 400;  // accept when ZMSSD / n^2 is below
  // P3P-RANSAC on the matches: threshold in level-0 pixels, minimum inliers for a pose.
  CoarsePoseOptions ransac;
  bool Check(std::string* error) const;
};

struct CoarsePatchResult {
  int projected = 0;                 // map points predicted inside the image with a coarse patch
  int matched = 0;                   // their patch matches at the coarse level
  bool ok = false;                   // RANSAC found a pose with ransac.min_inliers inliers
  Rigid3d cam_from_world;            // the RANSAC pose; the prior when !ok
  std::vector<Association> matches;  // RANSAC inliers (empty when !ok), by map point id
  int inliers_before_fallback = -1;  // SearchWithFallback: the first search's, when a retry won
};

class CoarsePatchSearch {
 public:
  explicit CoarsePatchSearch(CoarsePatchSearchOptions options = {});

  // Keeps `left_image` (the keyframe's, CV_8UC1, level 0) at the coarse level.
  void AddKeyframe(KeyframeId id, const cv::Mat& left_image);
  int num_keyframes() const { return static_cast<int>(images_.size()); }

  // The coarse stage for the points `ids` of `map` in the image `image` (left, level 0) with
  // its corners `corners` (all levels); radius_px > 0 replaces options.radius_px.
  CoarsePatchResult Search(const Map& map, const std::vector<MapPointId>& ids, const cv::Mat& image,
                           const std::vector<features::Corner>& corners, const Rigid3d& prior_cam_from_world,
                           double border_px, double radius_px = 0.0) const;

  // Search around `prior`; with fewer than `enough` RANSAC inliers and fallback_radius_px > 0
  // also around `held` (the last tracked pose: the motion stopped) and within
  // fallback_radius_px of `prior` (the motion changed faster than the decaying velocity
  // follows, e.g. where a tight turn starts or ends), as the SURF coarse pass does: the result
  // with most inliers.
  CoarsePatchResult SearchWithFallback(const Map& map, const std::vector<MapPointId>& ids,
                                       const cv::Mat& image, const std::vector<features::Corner>& corners,
                                       const Rigid3d& prior, const Rigid3d& held, double border_px,
                                       int enough, double fallback_radius_px) const;

  const CoarsePatchSearchOptions& options() const { return options_; }

 private:
  // The frame's side of a search, the same for every retry of SearchWithFallback: its image at
  // the coarse level and the corners' level-0 pixels (in a grid) and coarse-level pixels.
  struct Frame {
    cv::Mat level_image;
    std::vector<Eigen::Vector2d> pixels;
    std::vector<cv::Point> at_level;
    PointGrid grid;
  };
  Frame PrepareFrame(const Map& map, const cv::Mat& image, const std::vector<features::Corner>& corners) const;
  CoarsePatchResult SearchFrame(const Map& map, const std::vector<MapPointId>& ids, const cv::Mat& image,
                                const Frame& frame, const Rigid3d& prior_cam_from_world, double border_px,
                                double radius_px) const;

  // The point's patch at the coarse level from the newest left observation in a kept image;
  // false when there is none or it does not fit.
  bool CoarsePatch(const MapPoint& point, features::Patch* patch) const;

  CoarsePatchSearchOptions options_;
  std::map<KeyframeId, cv::Mat> images_;  // left images at options_.level
};

// The image at pyramid level `level` (2x2 averaging, as the corners' pyramid); empty when the
// pyramid stops before it.
cv::Mat PyramidLevel(const cv::Mat& grey, int level);

}  // namespace vismap::frontend
