// Full-loop bundle adjustment (thesis §5.4.2, Fig. 5.9 e): the local adjuster
// (frontend/local_ba.h) in its second configuration, over every keyframe and every map point,
// with the plain least-squares cost (Eq. 3.9: the loop's outliers were removed by the robust
// localization, duplicate_merge.h) and the sparse Schur complement on SuiteSparse's CHOLMOD
// (schur_lm, stereo_ba_solver.h, or Ceres SPARSE_SCHUR on one thread), deterministic. The
// first keyframe is fixed (the world frame, §5.2). Started from the pose graph's solution
// (pose_graph.h) it needs few iterations; it stops early when the relative cost change falls
// below function_tolerance.
#pragma once

#include <string>
#include <vector>

#include "pipeline/frontend/local_ba.h"
#include "pipeline/frontend/map.h"

namespace vismap::loop {

struct FullBaOptions {
  int max_iterations = 20;
  double function_tolerance = 1e-6;
  // schur_lm (ours, stereo_ba_solver.h: Ceres's sparse_schur iterations up to rounding, with
  // the reduced system sparse on CHOLMOD and the evaluations on threads; 2x faster on one),
  // or Ceres's sparse_schur, iterative_schur, dense_schur.
  std::string linear_solver = "schur_lm";
  bool robust = false;                         // true: Tukey as local BA (not the thesis)
  // Observations beyond 4.6851 sigma after the solve are removed (and points left with fewer
  // than two); the thesis keeps them (false).
  bool remove_outliers = false;
  bool Check(std::string* error) const;
  // The adjuster's options for this configuration.
  frontend::LocalBaOptions ToAdjusterOptions() const;
};

// Every keyframe free but the first (fixed), every point.
frontend::LocalBaConfig SelectWholeMap(const frontend::Map& map);

// `factors`: relative-pose factors (e.g. odometry, fusion/odometry_factors.h) added to the
// problem as local BA adds them (LocalBaConfig::relative_pose_factors). `threads`: the
// schur_lm solver's evaluations (the same bytes for any count; Ceres's solvers use one).
frontend::LocalBaSummary RunFullBundleAdjustment(const FullBaOptions& options,
                                                 const std::vector<frontend::RelativePoseFactor>& factors,
                                                 frontend::Map* map, int threads = 1);

}  // namespace vismap::loop
