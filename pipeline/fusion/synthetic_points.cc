#include "pipeline/fusion/synthetic_points.h"

#include <algorithm>
#include <random>
#include <vector>

namespace vismap::fusion {

using frontend::CameraSide;
using frontend::KeyframeId;
using frontend::Observation;

namespace {

// The observations of `point_in_world` in both cameras of a keyframe at `world_from_left`
// (measured, i.e. distorted, pixels inside the image).
void Observe(const frontend::StereoRig& rig, KeyframeId id, const Rigid3d& world_from_left,
             const Eigen::Vector3d& point_in_world, std::vector<Observation>* observations) {
  const Eigen::Vector3d in_left = world_from_left.Inverse() * point_in_world;
  for (CameraSide side : {CameraSide::kLeft, CameraSide::kRight}) {
    const Eigen::Vector3d in_cam = side == CameraSide::kLeft ? in_left : rig.right_from_left * in_left;
    if (in_cam.z() < 0.1) continue;
    const Eigen::Vector2d pixel = rig.camera(side).Project(in_cam);
    if (rig.camera(side).InImage(pixel, 1.0)) observations->push_back({id, side, pixel});
  }
}

}  // namespace

SyntheticPointsSummary AddSyntheticPoints(KeyframeId weak,
                                          const std::map<KeyframeId, Rigid3d>& weak_from_keyframe,
                                          const SyntheticPointOptions& options, frontend::Map* map) {
  SyntheticPointsSummary summary;
  const frontend::StereoRig& rig = map->rig();
  const PinholeCamera& left = rig.left;
  const Rigid3d world_from_weak = map->keyframe(weak).world_from_left;
  std::mt19937_64 rng(options.seed + static_cast<uint64_t>(weak.value));
  std::uniform_real_distribution<double> u(0.05, 0.95);
  std::uniform_real_distribution<double> depth(options.min_depth_m, options.max_depth_m);
  // Enough draws that a keyframe sharing a fraction of its view with the previous one still
  // gets its points; a keyframe sharing nothing gets none after a bounded effort.
  const int max_draws = 20 * options.max_points;
  while (summary.points < options.max_points && summary.draws < max_draws) {
    ++summary.draws;
    const double x = (u(rng) * left.width - left.cx) / left.fx;
    const double y = (u(rng) * left.height - left.cy) / left.fy;
    const double z = depth(rng);
    const Eigen::Vector3d point_in_world = world_from_weak * Eigen::Vector3d(x * z, y * z, z);
    std::vector<Observation> observations;
    Observe(rig, weak, world_from_weak, point_in_world, &observations);
    const size_t own = observations.size();
    for (const auto& [id, weak_from_k] : weak_from_keyframe) {
      if (id == weak || !map->HasKeyframe(id)) continue;
      Observe(rig, id, world_from_weak * weak_from_k, point_in_world, &observations);
    }
    if (own == 0 || observations.size() == own) continue;  // links to no other keyframe
    std::sort(observations.begin(), observations.end(), [](const Observation& a, const Observation& b) {
      return a.keyframe < b.keyframe || (a.keyframe == b.keyframe && a.camera < b.camera);
    });
    frontend::MapPoint point;
    point.position_in_world = point_in_world;
    point.source_keyframe = weak;
    point.synthetic = true;
    point.observations = std::move(observations);
    summary.observations += static_cast<int>(point.observations.size());
    map->AddPoint(std::move(point));
    ++summary.points;
  }
  return summary;
}

}  // namespace vismap::fusion
