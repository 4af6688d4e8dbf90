#include "pipeline/frontend/motion_model.h"

#include <algorithm>

namespace vismap::frontend {

bool MotionModelOptions::Check(std::string* error) const {
  if (!(decay >= 0.0 && decay < 1.0)) {
    *error = "motion model: decay must be in [0, 1)";
    return false;
  }
  if (!(max_extrapolation_s > 0.0)) {
    *error = "motion model: max_extrapolation_s must be > 0";
    return false;
  }
  return true;
}

void DecayingVelocityModel::Reset() {
  has_pose_ = false;
  velocity_.setZero();
}

bool DecayingVelocityModel::Update(double timestamp, const Rigid3d& world_from_cam) {
  bool in_order = true;
  if (has_pose_) {
    const double dt = timestamp - last_timestamp_;
    if (dt > 0.0) {
      const Eigen::Matrix<double, 6, 1> measured =
          (last_world_from_cam_.Inverse() * world_from_cam).Log() / dt;
      velocity_ = options_.decay * velocity_ + (1.0 - options_.decay) * measured;  // Eq. 4.6
    } else {
      in_order = false;
    }
  }
  has_pose_ = true;
  last_timestamp_ = in_order ? timestamp : last_timestamp_;
  last_world_from_cam_ = world_from_cam;
  return in_order;
}

Rigid3d DecayingVelocityModel::Predict(double timestamp) const {
  const double dt = std::clamp(timestamp - last_timestamp_, 0.0, options_.max_extrapolation_s);
  return last_world_from_cam_ * Rigid3d::Exp(velocity_ * dt);
}

}  // namespace vismap::frontend
