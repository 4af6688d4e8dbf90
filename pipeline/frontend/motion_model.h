// Decaying-velocity motion model (thesis §4.2.1, Eq. 4.6) with timestamps instead of a fixed
// frame rate, so dropped frames are extrapolated over the real time gap.
//
// The velocity is a body-frame twist per second, v = Log(prev_from_cur) / dt, smoothed as
// v_t = decay * v_{t-1} + (1 - decay) * v_measured (decay = 0.5 in the thesis).
#pragma once

#include <Eigen/Core>
#include <string>

#include "pipeline/core/geometry.h"

namespace vismap::frontend {

struct MotionModelOptions {
  double decay = 0.5;
  // Prediction extrapolates at most this long; a longer gap (a stretch of missing frames)
  // would carry an old velocity too far.
  double max_extrapolation_s = 1.0;
  bool Check(std::string* error) const;
};

class DecayingVelocityModel {
 public:
  explicit DecayingVelocityModel(MotionModelOptions options = {}) : options_(options) {}

  // Forgets pose and velocity (after the tracker lost the camera).
  void Reset();
  // Keeps the velocity but zeroes it (e.g. when a frame could not be corrected).
  void StopVelocity() { velocity_.setZero(); }
  // Feeds the corrected pose of the frame at `timestamp`. A timestamp not after the previous
  // one updates the pose but not the velocity, and returns false (out-of-order input).
  bool Update(double timestamp, const Rigid3d& world_from_cam);
  // Replaces the last pose (e.g. by its bundle-adjusted value) without touching the velocity.
  void ReplaceLastPose(const Rigid3d& world_from_cam) { last_world_from_cam_ = world_from_cam; }
  // The predicted pose at `timestamp` (the last pose when nothing was fed yet).
  Rigid3d Predict(double timestamp) const;

  bool has_pose() const { return has_pose_; }
  double last_timestamp() const { return last_timestamp_; }
  const Rigid3d& last_pose() const { return last_world_from_cam_; }
  const Eigen::Matrix<double, 6, 1>& velocity() const { return velocity_; }

 private:
  MotionModelOptions options_;
  bool has_pose_ = false;
  double last_timestamp_ = 0.0;
  Rigid3d last_world_from_cam_;
  Eigen::Matrix<double, 6, 1> velocity_ = Eigen::Matrix<double, 6, 1>::Zero();
};

}  // namespace vismap::frontend
