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
#pragma once

#include <string>

#include "pipeline/frontend/map.h"

namespace vismap::frontend {

struct LoopClosure {
  bool closed = false;
  KeyframeId match;  // the old keyframe the new one was localized against
  int inliers = 0;   // its pose inliers
  double correction_m = 0.0;  // how far the new keyframe's centre moved
  std::string note;
};

class LoopClosingHook {
 public:
  virtual ~LoopClosingHook() = default;

  // A keyframe was added (the map start, a re-initialization or a tracked keyframe; left
  // keypoints and SURF rows stored in map->keyframe(id).features[kLeft]). Called in creation
  // order. The hook may move keyframes and points of *map (never add or remove them).
  // Deterministic for the same map and calls.
  virtual LoopClosure OnKeyframe(KeyframeId keyframe, Map* map) = 0;
};

// The tracking set after a loop: the points of the `keyframes` keyframes nearest to the current
// camera, by centre distance among those whose viewing direction lies within max_angle_deg.
struct MapReuseOptions {
  double max_angle_deg = 60.0;
};

}  // namespace vismap::frontend
