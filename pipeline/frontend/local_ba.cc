#include "pipeline/frontend/local_ba.h"

#include <ceres/ceres.h>
#include <ceres/product_manifold.h>

#include <array>
#include <cmath>
#include <deque>
#include <map>
#include <memory>
#include <vector>

#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/core/parallel_slices.h"
#include "pipeline/frontend/reprojection_cost.h"
#include "pipeline/frontend/stereo_ba_solver.h"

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
  if (linear_solver != "schur_lm" && linear_solver != "dense_schur" && linear_solver != "sparse_schur" &&
      linear_solver != "iterative_schur") {
    *error = "BA: linear_solver must be schur_lm, dense_schur, sparse_schur or iterative_schur";
    return false;
  }
  if (!(function_tolerance >= 0.0)) {
    *error = "BA: function_tolerance must be >= 0";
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
  KeyframeId keyframe;
  bool fixed = false;
  // left_from_world: rotation quaternion x, y, z, w, then translation x, y, z.
  std::array<double, 7> pose;
  Rigid3d ToRigid() const {
    return Rigid3d(Eigen::Quaterniond(pose[3], pose[0], pose[1], pose[2]),
                   Eigen::Vector3d(pose[4], pose[5], pose[6]));
  }
};

struct Residual {
  int point = 0;  // indices into the BA's point and pose arrays
  int pose = 0;
  MapPointId point_id;
  KeyframeId keyframe;
  CameraSide camera = CameraSide::kLeft;
  Eigen::Vector2d observed_ideal;  // the measured pixel undistorted onto the ideal pinhole (Observation)
};

// The window's unknowns in flat arrays: Ceres keeps pointers into them, and the order of the
// points (the config's) is the order Ceres eliminates them in.
struct BaState {
  std::vector<PoseBlock> poses;  // free keyframes, then fixed ones, by id
  std::vector<Eigen::Vector3d> points;
  std::vector<Residual> residuals;
};

// Reprojection error norm of each residual in ideal pixels, or a negative value when the point
// is not in front of the camera (cannot be linearized).
// Observations a thread at least when a loop over them is split (parallel_slices.h).
constexpr size_t kMinObservationsPerThread = 1500;

std::vector<double> ResidualNorms(const BaState& s, const StereoRig& rig, int threads) {
  std::vector<Rigid3d> left_from_world;
  left_from_world.reserve(s.poses.size());
  for (const PoseBlock& b : s.poses) left_from_world.push_back(b.ToRigid());
  std::vector<double> norms(s.residuals.size());
  ForSlices(s.residuals.size(), threads, kMinObservationsPerThread, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const Residual& r = s.residuals[i];
      Eigen::Vector3d p = left_from_world[r.pose] * s.points[r.point];
      if (r.camera == CameraSide::kRight) p = rig.right_from_left * p;
      norms[i] = p.z() > 1e-6 ? (rig.camera(r.camera).ProjectIdeal(p) - r.observed_ideal).norm() : -1.0;
    }
  });
  return norms;
}

double RobustScale(const std::vector<double>& norms, double min_sigma_px) {
  std::vector<double> in_front;
  in_front.reserve(norms.size());
  for (double n : norms) {
    if (n >= 0.0) in_front.push_back(n);
  }
  return std::max(RobustSigma(in_front, 2), min_sigma_px);
}

double InlierRms(const std::vector<double>& norms, double k) {
  double sum = 0.0;
  int n = 0;
  for (double e : norms) {
    if (e >= 0.0 && e <= k) {
      sum += e * e;
      ++n;
    }
  }
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}

ceres::LinearSolverType LinearSolverType(const std::string& name) {
  if (name == "sparse_schur") return ceres::SPARSE_SCHUR;
  if (name == "iterative_schur") return ceres::ITERATIVE_SCHUR;
  return ceres::DENSE_SCHUR;  // a window has few cameras
}

}  // namespace

// Everything one local BA reads and writes, copied out of the map.
struct LocalBaJob::State {
  LocalBaOptions options;
  StereoRig rig;
  std::vector<MapPointId> point_ids;  // the config's points, in the order of s.points
  BaState s;
  std::map<KeyframeId, int> pose_index;
  std::vector<RelativePoseFactor> factors;  // those touching a free keyframe
  bool nothing_to_do = false;
  std::vector<double> final_norms;  // after the solve; empty when it failed
  LocalBaSummary summary;

  double FactorCost() const {
    double cost = 0.0;
    for (const RelativePoseFactor& f : factors) {
      cost +=
          0.5 * RelativePoseResidual(s.poses[pose_index.at(f.a)].ToRigid(),
                                     s.poses[pose_index.at(f.b)].ToRigid(), f.a_from_b, f.sqrt_information)
                    .squaredNorm();
    }
    return cost;
  }
};

LocalBaJob::LocalBaJob(const LocalBaConfig& config, const LocalBaOptions& options, const Map& map)
    : state_(std::make_unique<State>()) {
  const Stopwatch watch;
  State& st = *state_;
  st.options = options;
  st.rig = map.rig();
  BaState& s = st.s;
  auto add_pose = [&](KeyframeId id, bool fixed) {
    const Rigid3d left_from_world = map.keyframe(id).world_from_left.Inverse();
    const Eigen::Quaterniond& q = left_from_world.rotation;
    const Eigen::Vector3d& t = left_from_world.translation;
    st.pose_index[id] = static_cast<int>(s.poses.size());
    s.poses.push_back(PoseBlock{id, fixed, {q.x(), q.y(), q.z(), q.w(), t.x(), t.y(), t.z()}});
  };
  for (KeyframeId id : config.free_keyframes) add_pose(id, false);
  for (KeyframeId id : config.fixed_keyframes) add_pose(id, true);
  s.points.reserve(config.points.size());
  st.point_ids.assign(config.points.begin(), config.points.end());
  for (MapPointId id : config.points) {
    const MapPoint& p = map.point(id);
    const int point = static_cast<int>(s.points.size());
    s.points.push_back(p.position_in_world);
    for (const Observation& o : p.observations) {
      const auto pose = st.pose_index.find(o.keyframe);
      if (pose == st.pose_index.end()) continue;
      s.residuals.push_back({point, pose->second, id, o.keyframe, o.camera, o.ideal_pixel});
    }
  }
  // Relative-pose factors touching a free keyframe; their other keyframe enters fixed if it is
  // not in the window.
  for (const RelativePoseFactor& f : config.relative_pose_factors) {
    if (!config.free_keyframes.count(f.a) && !config.free_keyframes.count(f.b)) continue;
    for (KeyframeId k : {f.a, f.b}) {
      if (!st.pose_index.count(k)) add_pose(k, true);
    }
    st.factors.push_back(f);
  }
  LocalBaSummary& summary = st.summary;
  summary.relative_pose_factors = static_cast<int>(st.factors.size());
  summary.initial_factor_cost = st.FactorCost();
  summary.free_keyframes = static_cast<int>(config.free_keyframes.size());
  summary.fixed_keyframes = static_cast<int>(s.poses.size()) - summary.free_keyframes;
  summary.points = static_cast<int>(s.points.size());
  summary.observations = static_cast<int>(s.residuals.size());
  st.nothing_to_do = (s.residuals.empty() && st.factors.empty()) || config.free_keyframes.empty();
  summary.seconds = watch.Seconds();
}

LocalBaJob::~LocalBaJob() = default;

void LocalBaJob::Solve(int threads) {
  State& st = *state_;
  if (st.nothing_to_do) return;
  const Stopwatch watch;
  BaState& s = st.s;
  LocalBaSummary& summary = st.summary;
  const LocalBaOptions& options = st.options;
  const StereoRig& rig = st.rig;
  std::vector<std::unique_ptr<ceres::CostFunction>> factor_costs;
  for (const RelativePoseFactor& f : st.factors)
    factor_costs.push_back(MakeRelativePoseCost(f.a_from_b, f.sqrt_information));

  // One cost per observation, built once; the problem is built once too and only rebuilt
  // when a round's set of linearizable (in front) observations differs from the last one.
  std::deque<StereoReprojectionCost> costs;
  for (const Residual& r : s.residuals) {
    costs.emplace_back(r.observed_ideal, rig.camera(r.camera), r.camera == CameraSide::kRight,
                       rig.right_from_left);
  }
  // Ceres's Tukey loss is 1/2 rho(s) = a^2/6 (1 - (1 - s/a^2)^3): Eq. 3.26 with k = a; the
  // wrapper lets each round change k without touching the residual blocks.
  ceres::LossFunctionWrapper loss(nullptr, ceres::TAKE_OWNERSHIP);
  ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>> pose_manifold;
  std::unique_ptr<ceres::Problem> problem;
  std::vector<bool> in_problem;
  auto build_problem = [&](const std::vector<bool>& use) {
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem = std::make_unique<ceres::Problem>(problem_options);
    for (size_t i = 0; i < s.residuals.size(); ++i) {
      if (!use[i]) continue;  // cannot be linearized; removed as an outlier below
      PoseBlock& b = s.poses[s.residuals[i].pose];
      problem->AddResidualBlock(&costs[i], &loss, b.pose.data(), s.points[s.residuals[i].point].data());
    }
    for (size_t i = 0; i < st.factors.size(); ++i) {
      problem->AddResidualBlock(factor_costs[i].get(), nullptr,
                                s.poses[st.pose_index.at(st.factors[i].a)].pose.data(),
                                s.poses[st.pose_index.at(st.factors[i].b)].pose.data());
    }
    for (PoseBlock& b : s.poses) {
      if (!problem->HasParameterBlock(b.pose.data())) continue;
      problem->SetManifold(b.pose.data(), &pose_manifold);
      if (b.fixed) problem->SetParameterBlockConstant(b.pose.data());
    }
  };

  summary.success = true;
  for (int round = 0; round < options.robust_rounds; ++round) {
    const std::vector<double> norms = ResidualNorms(s, rig, threads);
    summary.sigma_px = RobustScale(norms, options.min_sigma_px);
    summary.tukey_k_px = options.tukey_c * summary.sigma_px;
    if (round == 0) summary.initial_rms_px = InlierRms(norms, summary.tukey_k_px);
    std::vector<bool> in_front(norms.size());
    for (size_t i = 0; i < norms.size(); ++i) in_front[i] = norms[i] >= 0.0;
    if (options.linear_solver == "schur_lm") {
      // Our Levenberg-Marquardt (stereo_ba_solver.h): Ceres's iterations without its machinery.
      StereoBaProblem ba;
      for (PoseBlock& b : s.poses) {
        ba.poses.push_back(b.pose.data());
        ba.pose_fixed.push_back(b.fixed);
      }
      for (Eigen::Vector3d& p : s.points) ba.points.push_back(p.data());
      for (size_t i = 0; i < s.residuals.size(); ++i) {
        if (in_front[i]) ba.terms.push_back({s.residuals[i].pose, s.residuals[i].point, &costs[i]});
      }
      for (size_t i = 0; i < st.factors.size(); ++i)
        ba.factors.push_back(
            {st.pose_index.at(st.factors[i].a), st.pose_index.at(st.factors[i].b), factor_costs[i].get()});
      ba.tukey_a = options.robust ? summary.tukey_k_px : 0.0;
      StereoBaSolverOptions solver;
      solver.max_iterations = options.max_iterations;
      solver.function_tolerance = options.function_tolerance;
      solver.threads = threads;
      const StereoBaSolverSummary solved = SolveStereoBa(ba, solver);
      summary.iterations += solved.iterations;
      summary.initial_cost = solved.initial_cost;
      summary.final_cost = solved.final_cost;
      if (!solved.usable) {
        summary.success = false;
        break;
      }
      continue;
    }
    if (!problem || in_front != in_problem) {
      build_problem(in_front);
      in_problem = in_front;
    }
    if (options.robust) loss.Reset(new ceres::TukeyLoss(summary.tukey_k_px), ceres::TAKE_OWNERSHIP);

    ceres::Solver::Options solver_options;
    solver_options.linear_solver_type = LinearSolverType(options.linear_solver);
    solver_options.function_tolerance = options.function_tolerance;
    // Points first (eliminated), then the poses: what Ceres's automatic ordering finds, given
    // directly so Ceres need not search for an independent set every round.
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (Eigen::Vector3d& p : s.points) {
      if (problem->HasParameterBlock(p.data())) ordering->AddElementToGroup(p.data(), 0);
    }
    for (PoseBlock& b : s.poses) {
      if (problem->HasParameterBlock(b.pose.data())) ordering->AddElementToGroup(b.pose.data(), 1);
    }
    solver_options.linear_solver_ordering = ordering;
    solver_options.max_num_iterations = options.max_iterations;
    // One thread: with two, Ceres's Schur elimination adds blocks in a varying order and two
    // runs differ in the last bits (measured on the benchmark window).
    solver_options.num_threads = 1;
    // Levenberg-Marquardt damps with diag(J^T J) either way, so scaling the columns to unit
    // norm first gives the same steps in exact arithmetic (the final RMS agreed to 1e-14 px on
    // the KITTI window); without it Ceres saves two passes over the Jacobian per iteration.
    solver_options.jacobi_scaling = false;
    solver_options.logging_type = ceres::SILENT;
    ceres::Solver::Summary solver_summary;
    ceres::Solve(solver_options, problem.get(), &solver_summary);
    summary.iterations += static_cast<int>(solver_summary.iterations.size());
    summary.initial_cost = solver_summary.initial_cost;
    summary.final_cost = solver_summary.final_cost;
    if (!solver_summary.IsSolutionUsable()) {
      summary.success = false;
      break;
    }
  }
  if (summary.success) {
    st.final_norms = ResidualNorms(s, rig, threads);
    summary.sigma_px = RobustScale(st.final_norms, options.min_sigma_px);
    summary.tukey_k_px = options.tukey_c * summary.sigma_px;
    summary.final_rms_px = InlierRms(st.final_norms, summary.tukey_k_px);
    summary.final_factor_cost = st.FactorCost();
  }
  summary.seconds += watch.Seconds();
}

LocalBaSummary LocalBaJob::Apply(Map* map) const {
  const Stopwatch watch;
  const State& st = *state_;
  LocalBaSummary summary = st.summary;
  if (!summary.success) {
    summary.seconds += watch.Seconds();
    return summary;
  }
  const BaState& s = st.s;
  for (const PoseBlock& b : s.poses) {
    if (b.fixed) continue;
    map->mutable_keyframe(b.keyframe).world_from_left = b.ToRigid().Inverse();
  }
  for (size_t point = 0; point < st.point_ids.size(); ++point)
    map->mutable_point(st.point_ids[point]).position_in_world = s.points[point];
  if (st.options.remove_outliers) {
    for (size_t i = 0; i < s.residuals.size(); ++i) {
      const Residual& r = s.residuals[i];
      if (st.final_norms[i] < 0.0 || st.final_norms[i] > summary.tukey_k_px) {
        summary.observations_removed += map->RemoveObservation(r.point_id, r.keyframe, r.camera);
      }
    }
    for (MapPointId id : st.point_ids) {
      if (static_cast<int>(map->point(id).observations.size()) < st.options.min_observations) {
        map->RemovePoint(id);
        ++summary.points_removed;
      }
    }
  }
  summary.seconds += watch.Seconds();
  return summary;
}

LocalBaSummary RunLocalBundleAdjustment(const LocalBaConfig& config, const LocalBaOptions& options, Map* map,
                                        int threads) {
  LocalBaJob job(config, options, *map);
  job.Solve(threads);
  return job.Apply(map);
}

}  // namespace vismap::frontend
