// Association of an estimate with ground truth (thesis §6.1, Rawseeds toolkit steps 1-2):
// the estimate is interpolated at each ground-truth time inside its own span (linear
// position; planar: linear unwrapped heading; 3-D: slerp rotation).
#pragma once

#include <vector>

#include "evaluation/trajectory.h"

namespace vismap {

struct AssociationOptions {
  double t_start = -1e300;  // only ground truth inside [t_start, t_end]
  double t_end = 1e300;
  double max_gap = 0.0;     // > 0: skip GT times whose bracketing estimate samples are further apart [s]
};

struct Match {
  PoseSample gt;
  PoseSample est;  // interpolated at gt.t
};

struct Association {
  std::vector<Match> matches;
  int gt_in_window = 0;     // ground-truth samples inside [t_start, t_end]
  int outside_span = 0;     // of those, outside the estimate's time span
  int skipped_by_gap = 0;   // of those, skipped by max_gap
};

// The estimate's pose at time t (t must lie within its span); `hint` speeds up sequential calls.
PoseSample InterpolatePose(const Trajectory& trajectory, double t, size_t* hint);

Association Associate(const Trajectory& estimate, const Trajectory& ground_truth, const AssociationOptions& options);

}  // namespace vismap
