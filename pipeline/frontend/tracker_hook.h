// What another sensor may add to the tracker (thesis §5.5), without the front-end knowing
// where it comes from: pipeline/fusion implements it with wheel odometry, the track stage
// hands it to the Tracker. Every call is optional in effect: a hook with nothing to say for a
// time (no odometry there) returns false or leaves its arguments unchanged, and the tracker
// runs as vision only.
#pragma once

#include "pipeline/core/geometry.h"
#include "pipeline/frontend/local_ba.h"
#include "pipeline/frontend/map.h"

namespace vismap::frontend {

class TrackerHook {
 public:
  virtual ~TrackerHook() = default;

  // The prediction for the frame at `timestamp` from the last corrected pose (at
  // `last_timestamp`); `predicted` holds the motion model's and may be replaced.
  virtual void Predict(double last_timestamp, const Rigid3d& last_world_from_left, double timestamp,
                       Rigid3d* predicted) = 0;

  // Called after visual tracking with its inlier count (0 when lost). True when the frame's
  // pose is to come from the hook instead (e.g. too few features: the last pose shifted by
  // odometry); the pose is then written to `world_from_left`.
  virtual bool Fallback(double last_timestamp, const Rigid3d& last_world_from_left, double timestamp,
                        int visual_inliers, Rigid3d* world_from_left) = 0;

  // A keyframe was added (its own points created): the hook may add points (synthetic map
  // points) to the map before the local window is selected.
  virtual void OnKeyframe(KeyframeId keyframe, Map* map) = 0;

  // The local BA window of the newest keyframe was selected: the hook may add relative-pose
  // factors (odometry) to it.
  virtual void AddFactors(const Map& map, LocalBaConfig* config) = 0;
};

}  // namespace vismap::frontend
