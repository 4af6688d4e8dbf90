// Online loop closing as the tracker sees it (thesis §5.4.1 and §6.8): at each new keyframe
// something that knows the map's appearance (a vocabulary tree, pipeline/loop/tracker_loop_closer.h)
// is asked whether the keyframe sees an old place again. When it closes a loop it has already
// corrected the map (the keyframe's pose measured against the old place, the keyframes and
// points between moved accordingly), and from then on the tracker's tracking set is the points
// of the keyframes nearest to the current pose instead of the last ones (map reuse, §6.8), so
// a revisited place is tracked on its old points and adds no duplicates. The front-end does not
// know how the loop is found or corrected; the track stage hands the hook to the Tracker when
// the variant's "loops.online" is enabled.
//
//   tracker.SetLoopClosingHook(&closer);
//   // every keyframe, after its points are made and before its local BA:
//   //   LoopClosure c = hook->OnKeyframe(keyframe, &map);
//   //   c.closed: the map was corrected; the tracker switches to the nearest keyframes
//   // on map reuse, a tracked frame the keyframe policy did not take, every
//   // MapReuseOptions::revisit_query_distance_m metres driven (thesis §6.7 queries "every 10th image"):
//   //   if (hook->RevisitQuery(map, frame.index, pose, corners, surf_rows).loop) the frame becomes a
//   //   keyframe (no new points) and goes to OnKeyframe, where the loop is accepted as usual
// A lap driven again on map reuse makes almost no keyframes (the keyframe policy sees mapped
// ground), so without the revisit queries nothing would be queried there.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "pipeline/frontend/map.h"

namespace vismap::frontend {

struct LoopClosure {
  bool closed = false;
  KeyframeId match;  // the old keyframe the new one was localized against
  int inliers = 0;   // its pose inliers
  double correction_m = 0.0;  // how far the new keyframe's centre moved
  std::string note;
};

// A revisit query's answer: `loop` when the frame, were it the next keyframe, would close a
// loop against `match` (verified, the K_B heuristics and the loop separation passed).
struct RevisitAnswer {
  bool loop = false;
  KeyframeId match;
  int inliers = 0;
};

class LoopClosingHook {
 public:
  virtual ~LoopClosingHook() = default;

  // A keyframe was added (the map start, a re-initialization or a tracked keyframe; left
  // keypoints and SURF rows stored in map->keyframe(id).features[kLeft]). Called in creation
  // order. The hook may move keyframes and points of *map (never add or remove them).
  // Deterministic for the same map and calls.
  virtual LoopClosure OnKeyframe(KeyframeId keyframe, Map* map) = 0;

  // A tracked frame that is no keyframe (map reuse on): its left corners (distorted pixels) and
  // their SURF rows (CV_32F, one per corner). Changes nothing. Deterministic.
  virtual RevisitAnswer RevisitQuery(const Map& map, int frame_index, const Rigid3d& world_from_left,
                                     const std::vector<Eigen::Vector2d>& left_pixels,
                                     const cv::Mat& left_descriptors) = 0;
};

// The tracking set after a loop: the points of the `keyframes` keyframes nearest to the current
// camera, by centre distance among those whose viewing direction lies within max_angle_deg.
// revisit_query_distance_m > 0: on map reuse, a tracked frame that is no keyframe is queried
// (RevisitQuery) once the camera has moved that far since the last keyframe or query; 0: never.
struct MapReuseOptions {
  double max_angle_deg = 60.0;
  double revisit_query_distance_m = 0.0;
};

}  // namespace vismap::frontend
