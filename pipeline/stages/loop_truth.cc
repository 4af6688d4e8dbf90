#include "pipeline/stages/loop_truth.h"

#include <algorithm>
#include <cmath>

#include "evaluation/trajectory_io.h"

namespace vismap {

namespace {

constexpr double kMaxExtrapolationS = 0.5;

}  // namespace

std::map<frontend::KeyframeId, KeyframeTruth> TrueKeyframePoses(const StereoDataset& dataset,
                                                                const frontend::Map& map,
                                                                std::string* source) {
  std::map<frontend::KeyframeId, KeyframeTruth> out;
  TrajectoryReadOptions read;
  std::string path;
  const auto camera_poses = dataset.extra_files().find("camera_poses_tum");
  const bool camera = camera_poses != dataset.extra_files().end();
  if (camera) {
    path = camera_poses->second;
    read.format = "tum";
  } else {
    path = dataset.ground_truth_path();
    read.format = dataset.ground_truth_format();
    read.times_path = dataset.ground_truth_times_path();
    if (dataset.ground_truth_rate_hz() > 0.0) read.rate_hz = dataset.ground_truth_rate_hz();
  }
  *source = path;
  if (path.empty()) return out;
  const Trajectory gt = ReadTrajectory(path, read);
  if (gt.empty()) return out;
  auto direction_of = [&](const PoseSample& s) -> Eigen::Vector3d {
    if (gt.planar) return Eigen::Vector3d(std::cos(s.heading), std::sin(s.heading), 0.0);
    return s.rotation * Eigen::Vector3d::UnitZ();
  };
  for (const auto& [id, kf] : map.keyframes()) {
    const double t = kf.timestamp;
    if (t < gt.t_begin() - kMaxExtrapolationS || t > gt.t_end() + kMaxExtrapolationS) continue;
    const auto after = std::lower_bound(gt.samples.begin(), gt.samples.end(), t,
                                        [](const PoseSample& s, double time) { return s.t < time; });
    KeyframeTruth truth;
    if (after == gt.samples.begin() || after == gt.samples.end()) {
      const PoseSample& s = after == gt.samples.end() ? gt.samples.back() : gt.samples.front();
      truth.centre = s.position;
      truth.direction = direction_of(s);
    } else {
      const PoseSample& a = *(after - 1);
      const PoseSample& b = *after;
      const double w = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
      truth.centre = (1.0 - w) * a.position + w * b.position;
      truth.direction = ((1.0 - w) * direction_of(a) + w * direction_of(b)).normalized();
    }
    out[id] = truth;
  }
  return out;
}

bool IsTrueRevisit(const KeyframeTruth& a, const KeyframeTruth& b, double max_distance_m,
                   double max_angle_deg) {
  if ((a.centre - b.centre).norm() > max_distance_m) return false;
  const double cosine = std::clamp(a.direction.dot(b.direction), -1.0, 1.0);
  return std::acos(cosine) * 180.0 / M_PI <= max_angle_deg;
}

}  // namespace vismap
