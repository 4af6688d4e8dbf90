// A generated loop with drift and duplicates for the loop-correction tests and the full-BA benchmark
// (test-only, header only, explicit seed): keyframes 0.4 m apart on a circle (the camera looking along the
// direction of travel), each map point created by one keyframe at 4-12 m depth and observed
// by it and the next `track_keyframes - 1` keyframes in both cameras (0.5 px noise), with a
// random unit SURF-like descriptor per world point.
//
// The map is what a tracker leaves before loop closing: keyframe poses with accumulated drift
// (each step's relative pose off by a constant yaw bias and translation bias plus noise; the
// first keyframe exact), each point placed from its source keyframe's drifted pose (so the
// map is locally consistent), and the tracks that wrap past the last keyframe split into two
// points, an end copy (seen by the last keyframes) and a start copy (seen by the first ones),
// with descriptors a little apart: the duplicates of thesis Fig. 5.9 a. The loop
// (query = last keyframe, match = first) carries the true relative pose.
#pragma once

#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "pipeline/core/geometry.h"
#include "pipeline/frontend/map.h"
#include "pipeline/frontend/test_scene.h"
#include "pipeline/loop/loop_types.h"

namespace vismap::loop::testing {

struct DriftedLoopOptions {
  int keyframes = 120;
  int points = 4000;
  int track_keyframes = 5;
  double step_m = 0.4;
  double yaw_bias_rad = 0.002;  // per keyframe step
  double forward_bias = 0.01;   // relative error of each step's length
  double step_noise_m = 0.002, step_noise_rad = 0.0005;
  double pixel_noise = 0.5;
  double descriptor_noise = 0.02;  // per component of a duplicate's descriptor
  uint32_t seed = 1;
};

struct DriftedLoop {
  frontend::Map map{frontend::testing::MakeRig(false)};
  std::vector<Rigid3d> true_world_from_left;  // by keyframe index (= id)
  std::map<frontend::MapPointId, Eigen::Vector3d> true_points;
  std::map<frontend::MapPointId, int> world_point;  // map point -> generated world point
  int duplicates = 0;                               // pairs split at the wrap
  AcceptedLoop loop;
};

inline void MakeDriftedLoop(const DriftedLoopOptions& o, DriftedLoop* s) {
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double radius = o.keyframes * o.step_m / (2.0 * M_PI);
  const double dtheta = 2.0 * M_PI / o.keyframes;
  // True poses: on the circle x = r cos, z = r sin in the plane y = 0 (y down), travelling
  // counter-clockwise seen from above with the optical axis along the tangent.
  for (int i = 0; i < o.keyframes; ++i) {
    const double theta = dtheta * i;
    const Eigen::Vector3d centre(radius * std::cos(theta) - radius, 0.0, radius * std::sin(theta));
    const Eigen::Vector3d forward(-std::sin(theta), 0.0, std::cos(theta));
    const Eigen::Vector3d down(0.0, 1.0, 0.0);
    Eigen::Matrix3d r;  // world_from_left: columns are the camera axes x (right), y, z
    r.col(2) = forward;
    r.col(1) = down;
    r.col(0) = down.cross(forward);
    s->true_world_from_left.emplace_back(r, centre);
  }
  // Drifted poses from the relative ones.
  std::vector<Rigid3d> drifted = {s->true_world_from_left[0]};
  for (int i = 1; i < o.keyframes; ++i) {
    Rigid3d step = s->true_world_from_left[i - 1].Inverse() * s->true_world_from_left[i];
    step.translation *= 1.0 + o.forward_bias;
    Eigen::Matrix<double, 6, 1> xi = frontend::testing::RandomTwist(&rng, o.step_noise_m, o.step_noise_rad);
    xi(4) += o.yaw_bias_rad;  // about the camera's y axis: yaw for a level camera
    drifted.push_back(drifted.back() * step * Rigid3d::Exp(xi));
  }
  std::vector<frontend::KeyframeId> ids;
  for (int i = 0; i < o.keyframes; ++i) {
    frontend::Keyframe kf;
    kf.frame_index = i;
    kf.timestamp = i;
    kf.world_from_left = drifted[i];
    ids.push_back(s->map.AddKeyframe(kf));
  }
  const frontend::StereoRig& rig = s->map.rig();
  auto add_point = [&](int world, const Eigen::Vector3d& w, const std::vector<float>& descriptor, int source,
                       const std::vector<int>& observers) {
    frontend::MapPoint p;
    p.source_keyframe = ids[source];
    p.descriptor = descriptor;
    for (int k : observers) {
      const Eigen::Vector3d in_left = s->true_world_from_left[k].Inverse() * w;
      for (frontend::CameraSide side : {frontend::CameraSide::kLeft, frontend::CameraSide::kRight}) {
        const Eigen::Vector3d in_cam =
            side == frontend::CameraSide::kLeft ? in_left : rig.right_from_left * in_left;
        if (in_cam.z() < 0.5) continue;
        const Eigen::Vector2d px = rig.camera(side).Project(in_cam);
        if (!rig.camera(side).InImage(px, 1.0)) continue;
        p.observations.push_back({ids[k], side, px + o.pixel_noise * Eigen::Vector2d(n(rng), n(rng))});
      }
    }
    if (p.observations.size() < 2) return false;
    // Placed from the source keyframe's drifted pose, 1 cm triangulation noise.
    p.position_in_world = drifted[source] * (s->true_world_from_left[source].Inverse() * w) +
                          0.01 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const frontend::MapPointId id = s->map.AddPoint(p);
    s->true_points[id] = w;
    s->world_point[id] = world;
    return true;
  };
  for (int world = 0; world < o.points; ++world) {
    const int source = static_cast<int>(u(rng) * o.keyframes) % o.keyframes;
    const double z = 4.0 + 8.0 * u(rng);
    const Eigen::Vector3d in_source((2.0 * u(rng) - 1.0) * 0.55 * z, (2.0 * u(rng) - 1.0) * 0.4 * z, z);
    const Eigen::Vector3d w = s->true_world_from_left[source] * in_source;
    const std::vector<float> descriptor = frontend::testing::RandomUnitDescriptor(&rng);
    std::vector<int> end_side, start_side;
    for (int k = source; k < source + o.track_keyframes; ++k)
      (k < o.keyframes ? end_side : start_side).push_back(k % o.keyframes);
    const bool added = add_point(world, w, descriptor, source, end_side);
    if (start_side.empty() || !added) continue;
    std::vector<float> copy = descriptor;
    float norm = 0.f;
    for (float& v : copy) {
      v += static_cast<float>(o.descriptor_noise * n(rng));
      norm += v * v;
    }
    for (float& v : copy) v /= std::sqrt(norm);
    s->duplicates += add_point(world, w, copy, start_side.front(), start_side);
  }
  s->loop.query = ids.back();
  s->loop.match = ids.front();
  s->loop.match_from_query = s->true_world_from_left.front().Inverse() * s->true_world_from_left.back();
}

// Mean and last keyframe position error [m] against the truth.
inline void KeyframeErrors(const DriftedLoop& s, double* mean_m, double* last_m) {
  double sum = 0.0;
  for (const auto& [id, kf] : s.map.keyframes()) {
    const double e = (kf.world_from_left.translation - s.true_world_from_left[id.value].translation).norm();
    sum += e;
    *last_m = e;
  }
  *mean_m = sum / s.map.keyframes().size();
}

}  // namespace vismap::loop::testing
