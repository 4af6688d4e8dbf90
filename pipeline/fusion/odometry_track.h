// The wheel odometry of a dataset as the fusion uses it (thesis §5.5): the robot's planar
// pose in the odometry frame, interpolated at image times (InterpolateOdometry, theta along
// the shorter arc) and carried to the left camera through the calibration's robot_from_left:
//   odom_from_left(t) = odom_from_robot(x, y, theta)(t) * robot_from_left      (OdomFromLeft)
// The relative motion of the left camera between two times is then
//   left_a_from_left_b = odom_from_left(t_a)^-1 * odom_from_left(t_b),
// independent of where the odometry frame is.
//
// A time is covered when it lies within the samples' time span: no extrapolation, so frames
// before the first or after the last sample run as vision only. A dataset without odometry
// gives an empty track (vision only, KITTI); one whose samples do not overlap the images at
// all is bad input (CheckOverlap).
#pragma once

#include <string>
#include <vector>

#include "datasets/dataset.h"
#include "pipeline/core/geometry.h"

namespace vismap::fusion {

class OdometryTrack {
 public:
  OdometryTrack() = default;
  OdometryTrack(std::vector<OdometrySample> samples, const StereoCalibration& calibration);

  bool empty() const { return samples_.empty(); }
  size_t size() const { return samples_.size(); }
  double first_time() const { return samples_.front().timestamp; }
  double last_time() const { return samples_.back().timestamp; }
  bool Covers(double t) const { return !empty() && t >= first_time() && t <= last_time(); }
  // VISMAP_CHECK: Covers(t).
  Rigid3d OdomFromLeft(double t) const;
  // left_a_from_left_b; false (and `a_from_b` untouched) unless both times are covered.
  bool LeftFromLeft(double t_a, double t_b, Rigid3d* a_from_b) const;
  const Rigid3d& robot_from_left() const { return calibration_.robot_from_left; }

 private:
  std::vector<OdometrySample> samples_;
  StereoCalibration calibration_;
};

// InputError (`source`, "odometry ... does not overlap the images ...") when the track is not
// empty and covers none of the image times; returns the number of covered image times.
int CheckOverlap(const OdometryTrack& track, const std::vector<double>& image_times,
                 const std::string& source);

}  // namespace vismap::fusion
