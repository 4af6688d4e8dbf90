// A generated loop for the loop-closing tests: points with random SURF-like descriptors on
// a cylinder (radius 8 m) around a circular path (radius 3 m), the left camera looking
// outward, keyframes every 12 degrees (30 a lap). Keyframes of lap 2 get their own, duplicate
// map points and a drifted pose, as a tracker without loop closing would leave them.
// Test-only; seeded.
#pragma once

#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "pipeline/frontend/map.h"
#include "pipeline/frontend/test_scene.h"

namespace vismap::loop::testing {

constexpr int kKeyframesPerLap = 30;
constexpr int kSceneDims = 64;

// Random unit descriptors and perturbed copies: frontend/test_scene.h's.
using frontend::testing::Perturbed;
using frontend::testing::RandomUnitDescriptor;

// The true left camera at path angle theta (radians), looking outward; y is down.
inline Rigid3d WorldFromCameraOnCircle(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(s, 0, -c);
  r.col(1) = Eigen::Vector3d(0, 1, 0);
  r.col(2) = Eigen::Vector3d(c, 0, s);
  return Rigid3d(r, Eigen::Vector3d(3.0 * c, 0.0, 3.0 * s));
}

struct ScenePoint {
  Eigen::Vector3d position;
  std::vector<float> descriptor;
};

inline std::vector<ScenePoint> CylinderPoints(int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<ScenePoint> points;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * u(*rng);
    const double radius = 8.0 + 0.5 * (u(*rng) - 0.5);
    points.push_back({Eigen::Vector3d(radius * std::cos(a), 3.0 * u(*rng) - 1.5, radius * std::sin(a)),
                      RandomUnitDescriptor(rng)});
  }
  return points;
}

struct LoopScene {
  frontend::Map map{frontend::testing::MakeRig()};
  std::vector<Rigid3d> true_world_from_left;  // per keyframe id
};

// Adds a keyframe seeing `points` from `true_pose`, stored at `map_pose`; every visible point
// becomes an observation of the map point `point_of[i]` (created, at the position shifted by
// map_pose * true_pose^-1, when absent). 40 clutter features with random descriptors.
inline frontend::KeyframeId AddSceneKeyframe(LoopScene* scene, const std::vector<ScenePoint>& points,
                                             const Rigid3d& true_pose, const Rigid3d& map_pose,
                                             std::map<int, frontend::MapPointId>* point_of,
                                             std::mt19937* rng) {
  std::normal_distribution<double> pixel_noise(0.0, 0.5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const PinholeCamera& camera = scene->map.rig().left;
  frontend::Keyframe kf;
  kf.world_from_left = map_pose;
  kf.features[0].descriptor_size = kSceneDims;
  std::vector<std::pair<int, Eigen::Vector2d>> seen;
  const Rigid3d cam_from_world = true_pose.Inverse();
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d in_cam = cam_from_world * points[i].position;
    if (in_cam.z() < 0.5) continue;
    const Eigen::Vector2d pixel =
        camera.Project(in_cam) + Eigen::Vector2d(pixel_noise(*rng), pixel_noise(*rng));
    if (!camera.InImage(pixel, 8.0)) continue;
    seen.emplace_back(static_cast<int>(i), pixel);
    kf.features[0].keypoints.push_back(pixel);
    const std::vector<float> d = Perturbed(points[i].descriptor, 0.02f, rng);
    kf.features[0].descriptors.insert(kf.features[0].descriptors.end(), d.begin(), d.end());
  }
  for (int c = 0; c < 40; ++c) {
    kf.features[0].keypoints.emplace_back(20 + 600 * u(*rng), 20 + 440 * u(*rng));
    const std::vector<float> d = RandomUnitDescriptor(rng);
    kf.features[0].descriptors.insert(kf.features[0].descriptors.end(), d.begin(), d.end());
  }
  kf.frame_index = static_cast<int>(scene->true_world_from_left.size());
  kf.timestamp = kf.frame_index;
  const frontend::KeyframeId id = scene->map.AddKeyframe(kf);
  scene->true_world_from_left.push_back(true_pose);
  const Rigid3d map_from_true = map_pose * true_pose.Inverse();
  for (const auto& [i, pixel] : seen) {
    const frontend::Observation obs{id, frontend::CameraSide::kLeft, pixel};
    const auto it = point_of->find(i);
    if (it != point_of->end()) {
      scene->map.AddObservation(it->second, obs);
      continue;
    }
    frontend::MapPoint p;
    p.position_in_world = map_from_true * points[i].position;
    p.descriptor = points[i].descriptor;
    p.source_keyframe = id;
    p.observations = {obs};
    (*point_of)[i] = scene->map.AddPoint(p);
  }
  return id;
}

// `keyframes` keyframes around the circle; from lap 2 on, duplicate points and a pose drift of
// `drift` (applied to the lap-2 part of the map).
inline LoopScene MakeLoopScene(int keyframes, const Rigid3d& drift, uint32_t seed,
                               std::vector<ScenePoint>* points_out = nullptr) {
  std::mt19937 rng(seed);
  LoopScene scene;
  const std::vector<ScenePoint> points = CylinderPoints(4000, &rng);
  std::map<int, frontend::MapPointId> lap_points[2];
  for (int k = 0; k < keyframes; ++k) {
    const double theta = 2.0 * M_PI * k / kKeyframesPerLap;
    const int lap = k < kKeyframesPerLap ? 0 : 1;
    const Rigid3d truth = WorldFromCameraOnCircle(theta);
    AddSceneKeyframe(&scene, points, truth, lap == 0 ? truth : drift * truth, &lap_points[lap], &rng);
  }
  if (points_out) *points_out = points;
  return scene;
}

}  // namespace vismap::loop::testing
