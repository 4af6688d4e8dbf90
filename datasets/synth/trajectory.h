// The robot's motion through the synthetic building: a path of straight lines and circular
// fillets through waypoints, driven at about 0.5 m/s with speed variation, optional lateral
// jerks (heading follows the velocity, as for a differential drive), and small bumps in
// pitch, roll and height (the "ridges" of thesis §6.2). Plus the wheel odometry error model.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "datasets/dataset.h"
#include "datasets/synth/texture.h"
#include "pipeline/core/config.h"
#include "pipeline/core/geometry.h"

namespace vismap::synth {

struct MotionOptions {
  std::vector<Eigen::Vector2d> waypoints;
  bool closed = false;            // a loop through the waypoints
  int laps = 1;                   // loops: how often it is driven
  double overlap_m = 0.0;         // loops: drive this much past the start at the end
  double corner_radius = 1.0;     // fillet radius [m]
  double speed = 0.5;             // [m/s]
  double speed_variation = 0.08;  // relative amplitude of the slow speed change
  // The robot slows in curves so its yaw rate stays below this [deg/s], braking and
  // accelerating at 0.5 m/s^2 around them; 0 = no limit.
  double max_yaw_rate_deg_s = 0.0;
  double jerk_amplitude = 0.0;    // lateral jerk amplitude [m]; 0 = smooth
  double jerks_per_100m = 0.0;
  double bump_every_m = 15.0;  // mean distance between ridges
  double bump_pitch_deg = 1.2;
  double bump_height_m = 0.006;
  double vibration_deg = 0.08;  // continuous small pitch/roll vibration

  Json ToJson() const;
};

struct PlanarPose {
  double x = 0, y = 0, theta = 0;
};

class Trajectory {
 public:
  Trajectory(const MotionOptions& options, uint64_t seed);

  double duration() const { return duration_; }
  double length() const { return length_; }
  PlanarPose Planar(double t) const;
  // The 6-D robot pose: planar pose plus bumps (z, roll, pitch).
  Rigid3d WorldFromRobot(double t) const;
  // Yaw rate [rad/s] (for motion blur).
  double YawRate(double t) const;
  // The path's centre line (for the floor plan image).
  std::vector<Eigen::Vector2d> Polyline(double step_s) const;

 private:
  static constexpr double kDt = 0.001;
  std::vector<double> x_, y_, theta_;  // at t = i * kDt
  std::vector<double> bump_times_;
  double duration_ = 0.0, length_ = 0.0;
  double bump_pitch_, bump_height_, vibration_;
  uint64_t seed_;
};

struct OdometryErrorModel {
  double rate_hz = 25.0;
  double wheel_base_m = 0.5;
  double scale_right = 0.004;              // relative scale error of the right wheel
  double scale_left = 0.003;               // of the left wheel (their difference turns the heading)
  double scale_walk_per_sqrt_m = 0.00002;  // random walk of each scale error [1/sqrt(m)]
  double noise_per_sqrt_m = 0.001;         // white noise of each wheel's distance [m/sqrt(m)]
  double tick_m = 0.0001;                  // metres per encoder tick

  Json ToJson() const;
  OdometryErrorModel Scaled(double factor) const;  // all errors times factor
};

// Odometry samples (the -ODOMETRY_XYT columns) in the odometry frame = the robot at t0.
struct OdometryRow {
  double t = 0;
  int64_t counter = 0, ticks_right = 0, ticks_left = 0;
  double x = 0, y = 0, theta = 0;
};
std::vector<OdometryRow> SimulateOdometry(const Trajectory& trajectory, const OdometryErrorModel& model,
                                          double t0, uint64_t seed);

}  // namespace vismap::synth
