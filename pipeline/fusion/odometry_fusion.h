// Wheel odometry fused into the PTAM front-end (thesis §5.5, §6.5), as the tracker's hook
// (frontend/tracker_hook.h); the track stage builds it when the variant's "fusion" object is
// enabled and the dataset has odometry.
//   - prediction: the last corrected pose shifted by the odometry between the two image times
//     (instead of the decaying velocity of §4.2.1), when prediction = "odometry";
//   - fallback: a frame with fewer than min_visual_inliers inliers takes the last pose shifted
//     by odometry; the tracker keeps adding keyframes by distance (its navigation rule) and
//     returns to vision with the next frame that tracks, in the same gauge;
//   - synthetic map points (synthetic_points.h) for each weak keyframe (fewer than
//     weak_keyframe_points real points), linking it to the last keyframes;
//   - odometry factors (odometry_factors.h) between consecutive keyframes, given to every
//     local BA whose window they touch, and kept for the full-loop BA (factors()).
// Times the odometry does not cover run as vision only.
#pragma once

#include <map>
#include <vector>

#include "pipeline/frontend/tracker_hook.h"
#include "pipeline/fusion/fusion_options.h"
#include "pipeline/fusion/odometry_track.h"

namespace vismap::fusion {

struct FusionSummary {
  int predictions_from_odometry = 0;
  int frames_on_odometry = 0;
  int weak_keyframes = 0;
  int synthetic_points = 0;
  int synthetic_observations = 0;
  int odometry_factors = 0;  // made between consecutive keyframes
};

class OdometryFusion final : public frontend::TrackerHook {
 public:
  OdometryFusion(FusionOptions options, OdometryTrack track);

  void Predict(double last_timestamp, const Rigid3d& last_world_from_left, double timestamp,
               Rigid3d* predicted) override;
  bool Fallback(double last_timestamp, const Rigid3d& last_world_from_left, double timestamp,
                int visual_inliers, Rigid3d* world_from_left) override;
  void OnKeyframe(frontend::KeyframeId keyframe, frontend::Map* map) override;
  void AddFactors(const frontend::Map& map, frontend::LocalBaConfig* config) override;

  const FusionSummary& summary() const { return summary_; }
  // Every odometry factor made so far (consecutive keyframes), for the full-loop BA.
  const std::vector<frontend::RelativePoseFactor>& factors() const { return factors_; }
  // The weak keyframes, in order.
  const std::vector<frontend::KeyframeId>& weak_keyframes() const { return weak_; }

 private:
  FusionOptions options_;
  OdometryTrack track_;
  FusionSummary summary_;
  std::vector<frontend::RelativePoseFactor> factors_;
  std::vector<frontend::KeyframeId> weak_;
  bool have_last_keyframe_ = false;
  frontend::KeyframeId last_keyframe_;
  double last_keyframe_time_ = 0.0;
};

}  // namespace vismap::fusion
