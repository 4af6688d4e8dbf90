// A robot-mounted forward-looking left camera for the fusion unit tests: optical z = robot x
// (forward), optical x = robot -y, optical y = robot -z, at `offset` in the robot frame.
#pragma once

#include "datasets/dataset.h"

namespace vismap::fusion::testing {

inline StereoCalibration ForwardCamera(const Eigen::Vector3d& offset) {
  StereoCalibration c;
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  c.robot_from_left = Rigid3d(r, offset);
  return c;
}

}  // namespace vismap::fusion::testing
