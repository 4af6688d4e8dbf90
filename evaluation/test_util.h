// Synthetic trajectories for the evaluator's tests.
#pragma once

#include <cmath>
#include <random>

#include "evaluation/trajectory.h"

namespace vismap::testing {

// A planar robot path (x, y, heading) with curves: speed 0.5 m/s, `n` samples at `rate` Hz.
inline Trajectory PlanarPath(int n, double rate, double t0 = 100.0) {
  Trajectory traj;
  traj.planar = true;
  double x = 0, y = 0, th = 0;
  for (int i = 0; i < n; ++i) {
    const double t = t0 + i / rate;
    PoseSample s;
    s.t = t;
    s.position = {x, y, 0.0};
    s.heading = th;
    s.rotation = HeadingRotation(th);
    traj.samples.push_back(s);
    const double dt = 1.0 / rate;
    th += 0.3 * std::sin(0.05 * t) * dt;
    x += 0.5 * std::cos(th) * dt;
    y += 0.5 * std::sin(th) * dt;
  }
  return traj;
}

// A 3-D trajectory with varied rotations (for SE(3)/Sim(3) tests).
inline Trajectory Path3d(int n, double rate, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  Trajectory traj;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int i = 0; i < n; ++i) {
    PoseSample s;
    s.t = i / rate;
    s.position = p;
    s.rotation = q;
    traj.samples.push_back(s);
    p += Eigen::Vector3d(std::cos(0.01 * i), std::sin(0.013 * i), 0.3 * std::sin(0.007 * i)) * 0.05;
    q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(0.02, Eigen::Vector3d(noise(rng), noise(rng), noise(rng)).normalized())))
            .normalized();
  }
  return traj;
}

}  // namespace vismap::testing
