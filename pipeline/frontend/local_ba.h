// Local bundle adjustment (thesis §5.3, "Map Optimization"; robust BA of §3.3.3) with Ceres.
//
// Window: the last n = 10 keyframes and every map point they observe are free; every other
// keyframe observing one of those points enters the problem fixed. Cost: reprojection error
// in ideal (undistorted) pixels of both cameras of each keyframe, the right camera through
// the fixed stereo extrinsic, under Tukey's loss (Eq. 3.26) with k = 4.6851 sigma and sigma
// from Eq. 3.27 over the window's residuals. Afterwards observations beyond k are removed,
// and points left with fewer than two observations are removed.
//
// Pose parametrization: the thesis uses three Euler angles + translation. Euler angles have
// a singularity (gimbal lock at +-90 deg pitch) and a metric that depends on the attitude, so
// the same rotation error costs different steps in different directions. We store each
// keyframe's left_from_world as a unit quaternion with Ceres's EigenQuaternionManifold: a
// 3-parameter tangent update R <- Exp(delta) R at every iteration, minimal, singularity-free
// and isotropic, plus the 3-vector translation; both in one 7-parameter block per keyframe
// under the product of that manifold and R^3 (so the Schur complement has one 6x6 block per
// keyframe pair). Points are 3 Euclidean coordinates as in the thesis.
//
// Jacobians are hand-written (reprojection_cost.h; checked against automatic and numeric
// differentiation in reprojection_cost_test.cc). Solver: by default ("schur_lm") our
// Levenberg-Marquardt with the dense Schur complement (stereo_ba_solver.h), which takes the
// iterations Ceres's DENSE_SCHUR took (the same up to rounding, local_ba_test.cc) in about a
// third of the time (docs/performance.md). With Ceres: DENSE_SCHUR with the points
// eliminated (ordering given, not searched for), one thread (two are not byte-deterministic),
// no Jacobi column scaling (the same LM steps in exact arithmetic); the problem is built once
// and reused by the second robust round with the new Tukey scale.
//
// Full-loop BA (thesis §5.4.2) is this adjuster with another configuration (STYLE.md: one
// engine, two configs): every keyframe but the gauge's free, every point, plain least squares
// (robust = false, no outlier removal: the loop's outliers were removed before), the sparse
// Schur solver and more iterations with Ceres's relative-cost early stop; see
// pipeline/loop/full_ba.h. The defaults below are local BA's.
#pragma once

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "pipeline/core/robust.h"
#include "pipeline/frontend/map.h"
#include "pipeline/frontend/relative_pose_cost.h"

namespace vismap::frontend {

struct LocalBaOptions {
  int window_keyframes = 10;  // n of §5.3
  int max_iterations = 5;     // Levenberg-Marquardt iterations per robust round
  // Rounds of (sigma from Eq. 3.27 -> Tukey scale -> solve); the second round uses the sigma
  // of the refined residuals.
  int robust_rounds = 2;
  double tukey_c = kTukeyC;
  double min_sigma_px = 0.5;  // floor on sigma, as in pose refinement
  bool remove_outliers = true;
  int min_observations = 2;  // points with fewer after outlier removal are deleted
  // Tukey's loss (Eq. 3.26) when true; plain least squares (Eq. 3.9) when false.
  bool robust = true;
  // "schur_lm" (our Levenberg-Marquardt with the Schur complement, stereo_ba_solver.h: Ceres's
  // DENSE_SCHUR iterations at a third of the time on a window, its SPARSE_SCHUR ones at half on
  // the whole map, docs/performance.md), or Ceres with
  // "dense_schur" (a window's few cameras), "sparse_schur" (SuiteSparse; the whole map) or
  // "iterative_schur" (conjugate gradients with the Schur-Jacobi preconditioner).
  std::string linear_solver = "schur_lm";
  // Ceres's early stop: |delta cost| / cost below this ends a round (Ceres's default).
  double function_tolerance = 1e-6;
  bool Check(std::string* error) const;
};

// A measured relative pose between two keyframes' left cameras (relative_pose_cost.h), e.g.
// wheel odometry: a_from_b = a_from_world * b_from_world^-1, weighted by sqrt_information
// (tangent (rho, omega)); added to the problem without a robust loss.
struct RelativePoseFactor {
  KeyframeId a, b;
  Rigid3d a_from_b;
  Matrix6d sqrt_information = Matrix6d::Identity();
};

// What is free and what is fixed in one run (STYLE.md: per-call configuration).
struct LocalBaConfig {
  std::set<KeyframeId> free_keyframes;
  std::set<KeyframeId> fixed_keyframes;
  std::set<MapPointId> points;
  // Factors whose keyframes are both outside the free set are ignored; a keyframe of a factor
  // that is in neither set enters the problem fixed.
  std::vector<RelativePoseFactor> relative_pose_factors;
};

// The window of §5.3 for the map's last `window_keyframes` keyframes. When the window holds
// every keyframe, the oldest is fixed (it defines the world frame, §5.2).
LocalBaConfig SelectLocalWindow(const Map& map, int window_keyframes);

struct LocalBaSummary {
  bool success = false;
  int free_keyframes = 0, fixed_keyframes = 0, points = 0, observations = 0;
  int iterations = 0;
  double initial_rms_px = 0.0;  // inlier RMS before and after (residuals <= final k)
  double final_rms_px = 0.0;
  double sigma_px = 0.0;  // the last robust round's sigma
  double tukey_k_px = 0.0;
  int relative_pose_factors = 0;     // factors used
  double initial_factor_cost = 0.0;  // 1/2 sum |residual|^2 of those factors, before and after
  double final_factor_cost = 0.0;
  int observations_removed = 0;
  int points_removed = 0;
  double seconds = 0.0;
  double initial_cost = 0.0;  // Ceres's cost (1/2 sum of rho) at the start and end of the last round
  double final_cost = 0.0;
};

// One local BA in three steps, so that the solve can run beside the tracker (PTAM's mapping
// thread, Klein & Murray 2007 §6): the constructor copies the window's poses, points and
// observations out of the map; Solve reads and writes only the job (the map may be read
// meanwhile, by another thread too); Apply writes the poses and points back and removes the
// outliers, into a map whose window has not changed since the constructor. The three in a row
// are RunLocalBundleAdjustment, bit for bit.
class LocalBaJob {
 public:
  LocalBaJob(const LocalBaConfig& config, const LocalBaOptions& options, const Map& map);
  ~LocalBaJob();

  // `threads`: for the solver's per-term evaluations (schur_lm); the same bytes for any count.
  void Solve(int threads = 1);
  // The summary's seconds are those of all three steps.
  LocalBaSummary Apply(Map* map) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// `threads`: for the solver's per-term evaluations (schur_lm); the same bytes for any count.
LocalBaSummary RunLocalBundleAdjustment(const LocalBaConfig& config, const LocalBaOptions& options, Map* map,
                                        int threads = 1);

}  // namespace vismap::frontend
