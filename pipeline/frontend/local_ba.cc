#include "pipeline/frontend/local_ba.h"

#include <ceres/ceres.h>

#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/frontend/reprojection_cost.h"

namespace vismap::frontend {

bool LocalBaOptions::Check(std::string* error) const {
  if (window_keyframes < 1 || max_iterations < 1 || robust_rounds < 1) {
    *error = "local BA: window_keyframes, max_iterations and robust_rounds must be >= 1";
    return false;
  }
  if (!(tukey_c > 0.0) || !(min_sigma_px > 0.0) || min_observations < 1) {
    *error = "local BA: tukey_c > 0, min_sigma_px > 0, min_observations >= 1";
    return false;
  }
  return true;
}

LocalBaConfig SelectLocalWindow(const Map& map, int window_keyframes) {
  LocalBaConfig config;
  for (KeyframeId id : map.LastKeyframes(window_keyframes)) {
    config.free_keyframes.insert(id);
    for (MapPointId p : map.PointsObservedBy(id)) config.points.insert(p);
  }
  for (MapPointId p : config.points) {
    for (const Observation& o : map.point(p).observations) {
      if (!config.free_keyframes.count(o.keyframe)) config.fixed_keyframes.insert(o.keyframe);
    }
  }
  if (config.fixed_keyframes.empty() && !config.free_keyframes.empty()) {
    config.fixed_keyframes.insert(*config.free_keyframes.begin());
    config.free_keyframes.erase(config.free_keyframes.begin());
  }
  return config;
}

namespace {

struct PoseBlock {
  std::array<double, 4> q;  // x, y, z, w
  std::array<double, 3> t;
};

struct Residual {
  MapPointId point;
  KeyframeId keyframe;
  CameraSide camera;
  Eigen::Vector2d observed_ideal;
};

double ResidualNorm(const Residual& r, const std::map<KeyframeId, PoseBlock>& poses,
                    const std::map<MapPointId, Eigen::Vector3d>& points, const StereoRig& rig,
                    bool* in_front) {
  const PoseBlock& b = poses.at(r.keyframe);
  const Rigid3d left_from_world(Eigen::Quaterniond(b.q[3], b.q[0], b.q[1], b.q[2]),
                                Eigen::Vector3d(b.t[0], b.t[1], b.t[2]));
  Eigen::Vector3d p = left_from_world * points.at(r.point);
  if (r.camera == CameraSide::kRight) p = rig.right_from_left * p;
  *in_front = p.z() > 1e-6;
  if (!*in_front) return 1e300;
  return (rig.camera(r.camera).ProjectIdeal(p) - r.observed_ideal).norm();
}

}  // namespace

LocalBaSummary RunLocalBundleAdjustment(const LocalBaConfig& config, const LocalBaOptions& options,
                                        Map* map) {
  const Stopwatch watch;
  LocalBaSummary summary;
  const StereoRig& rig = map->rig();
  std::map<KeyframeId, PoseBlock> poses;
  auto add_pose = [&](KeyframeId id) {
    const Rigid3d left_from_world = map->keyframe(id).world_from_left.Inverse();
    const Eigen::Quaterniond& q = left_from_world.rotation;
    poses[id] = PoseBlock{
        {q.x(), q.y(), q.z(), q.w()},
        {left_from_world.translation.x(), left_from_world.translation.y(), left_from_world.translation.z()}};
  };
  for (KeyframeId id : config.free_keyframes) add_pose(id);
  for (KeyframeId id : config.fixed_keyframes) add_pose(id);
  std::map<MapPointId, Eigen::Vector3d> points;
  std::vector<Residual> residuals;
  for (MapPointId id : config.points) {
    const MapPoint& p = map->point(id);
    points[id] = p.position_in_world;
    for (const Observation& o : p.observations) {
      if (!poses.count(o.keyframe)) continue;
      const PinholeCamera& cam = rig.camera(o.camera);
      residuals.push_back(
          {id, o.keyframe, o.camera, cam.NormalizedToPixelIdeal(cam.PixelToNormalized(o.pixel))});
    }
  }
  summary.free_keyframes = static_cast<int>(config.free_keyframes.size());
  summary.fixed_keyframes = static_cast<int>(config.fixed_keyframes.size());
  summary.points = static_cast<int>(points.size());
  summary.observations = static_cast<int>(residuals.size());
  if (residuals.empty() || config.free_keyframes.empty()) {
    summary.seconds = watch.Seconds();
    return summary;
  }

  auto robust_scale = [&]() {
    std::vector<double> norms;
    for (const Residual& r : residuals) {
      bool in_front = false;
      const double n = ResidualNorm(r, poses, points, rig, &in_front);
      if (in_front) norms.push_back(n);
    }
    return std::max(RobustSigma(norms, 2), options.min_sigma_px);
  };
  auto inlier_rms = [&](double k) {
    double sum = 0.0;
    int n = 0;
    for (const Residual& r : residuals) {
      bool in_front = false;
      const double e = ResidualNorm(r, poses, points, rig, &in_front);
      if (in_front && e <= k) {
        sum += e * e;
        ++n;
      }
    }
    return n > 0 ? std::sqrt(sum / n) : 0.0;
  };

  summary.success = true;
  for (int round = 0; round < options.robust_rounds; ++round) {
    summary.sigma_px = robust_scale();
    summary.tukey_k_px = options.tukey_c * summary.sigma_px;
    if (round == 0) summary.initial_rms_px = inlier_rms(summary.tukey_k_px);
    ceres::Problem::Options problem_options;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    // Ceres's Tukey loss is 1/2 rho(s) = a^2/6 (1 - (1 - s/a^2)^3): Eq. 3.26 with k = a.
    ceres::TukeyLoss loss(summary.tukey_k_px);
    ceres::EigenQuaternionManifold quaternion_manifold;
    for (const Residual& r : residuals) {
      bool in_front = false;
      ResidualNorm(r, poses, points, rig, &in_front);
      if (!in_front) continue;  // cannot be linearized; removed as an outlier below
      const PinholeCamera& cam = rig.camera(r.camera);
      auto* cost = new StereoReprojectionCost(r.observed_ideal, cam, r.camera == CameraSide::kRight,
                                              rig.right_from_left);
      PoseBlock& b = poses[r.keyframe];
      problem.AddResidualBlock(cost, &loss, b.q.data(), b.t.data(), points[r.point].data());
    }
    for (auto& [id, b] : poses) {
      if (!problem.HasParameterBlock(b.q.data())) continue;
      problem.SetManifold(b.q.data(), &quaternion_manifold);
      if (config.fixed_keyframes.count(id)) {
        problem.SetParameterBlockConstant(b.q.data());
        problem.SetParameterBlockConstant(b.t.data());
      }
    }
    ceres::Solver::Options solver_options;
    solver_options.linear_solver_type = ceres::DENSE_SCHUR;  // a window has few cameras
    solver_options.max_num_iterations = options.max_iterations;
    solver_options.num_threads = 1;  // deterministic
    solver_options.logging_type = ceres::SILENT;
    ceres::Solver::Summary solver_summary;
    ceres::Solve(solver_options, &problem, &solver_summary);
    summary.iterations += static_cast<int>(solver_summary.iterations.size());
    if (!solver_summary.IsSolutionUsable()) {
      summary.success = false;
      break;
    }
  }
  if (summary.success) {
    summary.sigma_px = robust_scale();
    summary.tukey_k_px = options.tukey_c * summary.sigma_px;
    summary.final_rms_px = inlier_rms(summary.tukey_k_px);
    for (KeyframeId id : config.free_keyframes) {
      const PoseBlock& b = poses[id];
      const Rigid3d left_from_world(Eigen::Quaterniond(b.q[3], b.q[0], b.q[1], b.q[2]),
                                    Eigen::Vector3d(b.t[0], b.t[1], b.t[2]));
      map->mutable_keyframe(id).world_from_left = left_from_world.Inverse();
    }
    for (const auto& [id, position] : points) map->mutable_point(id).position_in_world = position;
    if (options.remove_outliers) {
      for (const Residual& r : residuals) {
        bool in_front = false;
        const double e = ResidualNorm(r, poses, points, rig, &in_front);
        if (!in_front || e > summary.tukey_k_px) {
          summary.observations_removed += map->RemoveObservation(r.point, r.keyframe, r.camera);
        }
      }
      for (const auto& [id, position] : points) {
        if (static_cast<int>(map->point(id).observations.size()) < options.min_observations) {
          map->RemovePoint(id);
          ++summary.points_removed;
        }
      }
    }
  }
  summary.seconds = watch.Seconds();
  return summary;
}

}  // namespace vismap::frontend
