// Levenberg-Marquardt with the Schur complement for the stereo bundle adjustment of local BA
// (local_ba.h; thesis §3.3.2, Eq. 3.19-3.21: the points are eliminated and the reduced camera
// system is solved, then the points are back-substituted). Up to 64 free poses (a local BA
// window) the reduced system is a dense matrix (Eigen's LLT, as DENSE_SCHUR); above (the full
// BA's hundreds of keyframes) its 6x6 blocks form a sparse matrix factored by CHOLMOD's
// supernodal Cholesky, as Ceres's SPARSE_SCHUR does with SuiteSparse.
//
// The same algorithm as Ceres's trust-region minimizer with LEVENBERG_MARQUARDT, DENSE_SCHUR
// and no Jacobi scaling, which local BA used before (Ceres 2.1, trust_region_minimizer.cc and
// levenberg_marquardt_strategy.cc): damping D = diag(J^T J) clamped to [1e-6, 1e32] divided by
// the trust-region radius (initially 1e4); a step is accepted when the actual cost decrease is
// more than 1e-3 of the model's, the radius then grows by 1 / max(1/3, 1 - (2 rho - 1)^3),
// a rejection halves it (then quarters, ...); the loss enters as Ceres's Corrector does for
// Tukey's (rho'' <= 0: residual and Jacobian scaled by sqrt(rho')); stops on max_iterations,
// |delta cost| <= function_tolerance * cost, |step| <= parameter_tolerance (|x| +
// parameter_tolerance), a gradient max-norm <= gradient_tolerance or 5 invalid steps in a row.
// Jacobians: the reprojection terms' in the tangent space directly (EvaluateTangent), the
// factors' ambient ones times the pose manifold's PlusJacobian, as Ceres chains them. So the iterates agree
// with Ceres's up to rounding (local_ba_test.cc compares them); what is saved is Ceres's general machinery
// (program evaluation, block-sparse matrices, its per-evaluation validity checks): per iteration one pass
// over the observations for the Jacobians, one for the Schur complement and one for the candidate's cost.
//
// Deterministic for any thread count: with `threads` > 1 the terms' residuals, Jacobians,
// costs and model changes are evaluated in parallel (each a function of its own term only)
// and every sum still runs serially in term order, so the bytes are the single thread's.
#pragma once

#include <ceres/cost_function.h>

#include <vector>

#include "pipeline/frontend/reprojection_cost.h"

namespace vismap::frontend {

// One reprojection term: a StereoReprojectionCost on pose block `pose` and point `point`.
struct StereoBaTerm {
  int pose = 0;
  int point = 0;
  const StereoReprojectionCost* cost = nullptr;
};

// A relative-pose factor (relative_pose_cost.h: 6 residuals on two 7-parameter pose blocks),
// without a loss.
struct StereoBaPoseFactor {
  int a = 0, b = 0;
  const ceres::CostFunction* cost = nullptr;
};

struct StereoBaProblem {
  // Pose blocks: 7 doubles each (unit quaternion x, y, z, w, then translation), updated on
  // the product of ceres::EigenQuaternionManifold and R^3; fixed ones are constant.
  std::vector<double*> poses;
  std::vector<bool> pose_fixed;
  std::vector<double*> points;  // 3 doubles each, world coordinates
  std::vector<StereoBaTerm> terms;
  std::vector<StereoBaPoseFactor> factors;
  double tukey_a = 0.0;  // Tukey's k on the reprojection terms (ceres::TukeyLoss(a)); 0: none
};

struct StereoBaSolverOptions {
  int max_iterations = 5;
  double function_tolerance = 1e-6;    // Ceres's defaults
  double parameter_tolerance = 1e-8;
  double gradient_tolerance = 1e-10;
  double initial_trust_region_radius = 1e4;
  int threads = 1;  // for the per-term evaluations; the result does not depend on it
};

struct StereoBaSolverSummary {
  bool usable = false;  // false: a non-finite cost at the start or 5 invalid steps in a row
  // Iteration records as Ceres counts them (Solver::Summary::iterations.size(): the start and
  // every step tried).
  int iterations = 0;
  int successful_steps = 0;
  double initial_cost = 0.0;  // 1/2 sum rho(|r|^2) (+ 1/2 |factor r|^2), at the start and end
  double final_cost = 0.0;
};

// Solves in place: the free poses and every point with a term are updated.
StereoBaSolverSummary SolveStereoBa(const StereoBaProblem& problem, const StereoBaSolverOptions& options);

}  // namespace vismap::frontend
