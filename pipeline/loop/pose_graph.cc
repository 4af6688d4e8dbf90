#include "pipeline/loop/pose_graph.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/ceres.h>
#include <ceres/product_manifold.h>
#include <ceres/rotation.h>

#include <array>

#include "pipeline/core/log.h"

namespace vismap::loop {

using frontend::KeyframeId;

bool PoseGraphOptions::Check(std::string* error) const {
  if (!(sigma_translation_m > 0.0) || !(sigma_rotation_rad > 0.0) || !(loop_sigma_factor > 0.0) ||
      max_iterations < 1) {
    *error = "pose graph: sigmas and loop_sigma_factor > 0, max_iterations >= 1";
    return false;
  }
  return true;
}

namespace {

// Residual of one edge: W (t_err, 2 vec(q_err)) with error = measured^-1 * i_from_j, the
// small-angle form of W Log_SE3 (the rotation part is the axis-angle to first order).
// Poses are world_from_left as (qx, qy, qz, qw, tx, ty, tz).
struct RelativePoseError {
  RelativePoseError(const Rigid3d& measured, double w_t, double w_r)
      : q_m(measured.rotation), t_m(measured.translation), w_t(w_t), w_r(w_r) {}

  template <typename T>
  bool operator()(const T* pose_i, const T* pose_j, T* residual) const {
    using Q = Eigen::Quaternion<T>;
    using V = Eigen::Matrix<T, 3, 1>;
    const Q q_i(pose_i[3], pose_i[0], pose_i[1], pose_i[2]);
    const Q q_j(pose_j[3], pose_j[0], pose_j[1], pose_j[2]);
    const V t_i(pose_i[4], pose_i[5], pose_i[6]);
    const V t_j(pose_j[4], pose_j[5], pose_j[6]);
    // i_from_j = world_from_i^-1 * world_from_j
    const Q q_ij = q_i.conjugate() * q_j;
    const V t_ij = q_i.conjugate() * (t_j - t_i);
    const Q q_m_inv = q_m.conjugate().cast<T>();
    const Q q_err = q_m_inv * q_ij;
    const V t_err = q_m_inv * (t_ij - t_m.cast<T>());
    for (int k = 0; k < 3; ++k) residual[k] = T(w_t) * t_err[k];
    residual[3] = T(2.0 * w_r) * q_err.x();
    residual[4] = T(2.0 * w_r) * q_err.y();
    residual[5] = T(2.0 * w_r) * q_err.z();
    if (q_err.w() < T(0)) {  // the same rotation with the shorter axis-angle
      for (int k = 3; k < 6; ++k) residual[k] = -residual[k];
    }
    return true;
  }

  Eigen::Quaterniond q_m;
  Eigen::Vector3d t_m;
  double w_t, w_r;
};

std::array<double, 7> ToBlock(const Rigid3d& p) {
  const Eigen::Quaterniond& q = p.rotation;
  return {q.x(), q.y(), q.z(), q.w(), p.translation.x(), p.translation.y(), p.translation.z()};
}

Rigid3d FromBlock(const std::array<double, 7>& b) {
  return Rigid3d(Eigen::Quaterniond(b[3], b[0], b[1], b[2]), Eigen::Vector3d(b[4], b[5], b[6]));
}

}  // namespace

std::vector<PoseGraphEdge> BuildPoseGraph(const frontend::Map& map, const std::vector<AcceptedLoop>& loops) {
  std::vector<PoseGraphEdge> edges;
  const frontend::Keyframe* previous = nullptr;
  for (const auto& [id, kf] : map.keyframes()) {
    if (previous) {
      edges.push_back({previous->id, id, previous->world_from_left.Inverse() * kf.world_from_left, false});
    }
    previous = &kf;
  }
  for (const AcceptedLoop& loop : loops) {
    if (map.HasKeyframe(loop.match) && map.HasKeyframe(loop.query))
      edges.push_back({loop.match, loop.query, loop.match_from_query, true});
  }
  return edges;
}

PoseGraphSummary OptimizePoseGraph(const std::vector<PoseGraphEdge>& edges, const PoseGraphOptions& options,
                                   std::map<KeyframeId, Rigid3d>* world_from_left) {
  const Stopwatch watch;
  PoseGraphSummary summary;
  summary.vertices = static_cast<int>(world_from_left->size());
  std::map<KeyframeId, std::array<double, 7>> blocks;
  for (const auto& [id, pose] : *world_from_left) blocks[id] = ToBlock(pose);
  ceres::Problem problem;
  for (const PoseGraphEdge& e : edges) {
    if (!blocks.count(e.from) || !blocks.count(e.to)) continue;
    const double f = e.loop ? options.loop_sigma_factor : 1.0;
    auto* cost = new ceres::AutoDiffCostFunction<RelativePoseError, 6, 7, 7>(new RelativePoseError(
        e.from_from_to, 1.0 / (f * options.sigma_translation_m), 1.0 / (f * options.sigma_rotation_rad)));
    problem.AddResidualBlock(cost, nullptr, blocks[e.from].data(), blocks[e.to].data());
    (e.loop ? summary.loop_edges : summary.odometry_edges)++;
  }
  if (summary.loop_edges + summary.odometry_edges == 0 || blocks.empty()) {
    summary.seconds = watch.Seconds();
    return summary;
  }
  for (auto& [id, block] : blocks) {
    if (!problem.HasParameterBlock(block.data())) continue;
    problem.SetManifold(
        block.data(),
        new ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>>());
  }
  double* gauge = blocks.begin()->second.data();
  if (problem.HasParameterBlock(gauge)) problem.SetParameterBlockConstant(gauge);
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary solver_summary;
  ceres::Solve(solver_options, &problem, &solver_summary);
  summary.success = solver_summary.IsSolutionUsable();
  summary.iterations = static_cast<int>(solver_summary.iterations.size());
  summary.initial_cost = solver_summary.initial_cost;
  summary.final_cost = solver_summary.final_cost;
  if (summary.success) {
    for (auto& [id, pose] : *world_from_left) pose = FromBlock(blocks[id]);
  }
  summary.seconds = watch.Seconds();
  return summary;
}

PoseGraphSummary InitializeByPoseGraph(const std::vector<AcceptedLoop>& loops,
                                       const PoseGraphOptions& options, frontend::Map* map) {
  std::map<KeyframeId, Rigid3d> before, after;
  for (const auto& [id, kf] : map->keyframes()) before[id] = kf.world_from_left;
  after = before;
  const PoseGraphSummary summary = OptimizePoseGraph(BuildPoseGraph(*map, loops), options, &after);
  if (!summary.success) return summary;
  for (const auto& [id, pose] : after) map->mutable_keyframe(id).world_from_left = pose;
  for (const auto& [id, p] : map->points()) {
    const auto source = before.find(p.source_keyframe);
    if (source == before.end()) continue;
    map->mutable_point(id).position_in_world =
        after[p.source_keyframe] * (source->second.Inverse() * p.position_in_world);
  }
  return summary;
}

}  // namespace vismap::loop
