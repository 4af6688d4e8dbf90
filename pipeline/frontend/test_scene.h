// Synthetic stereo scenes for the front-end unit tests: a rig, random 3-D points in a
// corridor, poses along a path, and noisy projections with a known fraction of outliers.
// Test-only; every generator takes an explicit seeded engine.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "pipeline/core/geometry.h"
#include "pipeline/frontend/map.h"

namespace vismap::frontend::testing {

// A SURF-like descriptor: Gaussian components, unit length.
inline std::vector<float> RandomUnitDescriptor(std::mt19937* rng, int dims = 64) {
  std::normal_distribution<float> g(0.f, 1.f);
  std::vector<float> d(dims);
  float norm = 0.f;
  for (float& v : d) {
    v = g(*rng);
    norm += v * v;
  }
  for (float& v : d) v /= std::sqrt(norm);
  return d;
}

// `d` plus Gaussian noise of `sigma` a component, back to unit length.
inline std::vector<float> Perturbed(const std::vector<float>& d, float sigma, std::mt19937* rng) {
  std::normal_distribution<float> g(0.f, sigma);
  std::vector<float> out = d;
  float norm = 0.f;
  for (float& v : out) {
    v += g(*rng);
    norm += v * v;
  }
  for (float& v : out) v /= std::sqrt(norm);
  return out;
}

// 640x480, f = 500 px, 12 cm baseline (the ICG rig of the thesis), optional distortion.
inline StereoRig MakeRig(bool distorted = false) {
  StereoRig rig;
  for (PinholeCamera* c : {&rig.left, &rig.right}) {
    c->width = 640;
    c->height = 480;
    c->fx = 500.0;
    c->fy = 500.0;
    c->cx = 319.5;
    c->cy = 239.5;
    if (distorted) c->kc = {-0.2, 0.05, 0.001, -0.0005, 0.0};
  }
  rig.right_from_left = Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.12, 0.0, 0.0));
  return rig;
}

// Points on the walls, floor and ceiling of a corridor along +z (camera frame at the origin:
// x right, y down, z forward): |x| = 2 or |y| = 1.2 planes, z in [z_min, z_max], with depth texture.
inline std::vector<Eigen::Vector3d> CorridorPoints(std::mt19937* rng, int n, double z_min, double z_max) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    const double z = z_min + (z_max - z_min) * u(*rng);
    const int wall = static_cast<int>(u(*rng) * 4.0);
    const double s = 2.0 * u(*rng) - 1.0;
    const double bump = 0.2 * (u(*rng) - 0.5);
    if (wall == 0) points.emplace_back(-2.0 + bump, 1.2 * s, z);
    if (wall == 1) points.emplace_back(2.0 + bump, 1.2 * s, z);
    if (wall == 2) points.emplace_back(2.0 * s, -1.2 + bump, z);
    if (wall >= 3) points.emplace_back(2.0 * s, 1.2 + bump, z);
  }
  return points;
}

// world_from_left along z with a gentle yaw; step metres apart.
inline std::vector<Rigid3d> PathPoses(int n, double step, double yaw_per_step) {
  std::vector<Rigid3d> poses;
  for (int i = 0; i < n; ++i) {
    const double yaw = yaw_per_step * i;
    const Eigen::Matrix3d r = So3Exp(Eigen::Vector3d(0.0, yaw, 0.0));
    poses.emplace_back(r, Eigen::Vector3d(0.3 * std::sin(0.2 * i), 0.0, step * i));
  }
  return poses;
}

inline Eigen::Matrix<double, 6, 1> RandomTwist(std::mt19937* rng, double sigma_t, double sigma_r) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix<double, 6, 1> xi;
  for (int i = 0; i < 3; ++i) xi(i) = sigma_t * n(*rng);
  for (int i = 3; i < 6; ++i) xi(i) = sigma_r * n(*rng);
  return xi;
}

}  // namespace vismap::frontend::testing
