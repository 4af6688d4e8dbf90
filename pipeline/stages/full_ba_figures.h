// The `ba` stage's before/after comparison (thesis Fig. 6.17): both per-frame trajectories
// against the ground truth through the evaluation `vismap run` makes (EvaluateAgainstGroundTruth
// with the run's completed EvalOptions, run_eval_options.h: the robot frame where the ground
// truth is of the robot, SE(2) after a plane fit for planar ground truth, Sim(3) otherwise),
// the mean ATE and the last camera's (robot's) error of each, and a top-view PNG (ground truth grey, before
// blue, after green, the last cameras circled). Without ground truth the PNG shows both estimates in the
// world frame's x-z plane (the first left camera's; y points down).
#pragma once

#include <optional>
#include <string>

#include "evaluation/eval_stage.h"
#include "evaluation/trajectory.h"
#include "pipeline/core/config.h"

namespace vismap {

struct BeforeAfterErrors {
  double ate_mean_before_m = 0.0, ate_mean_after_m = 0.0;
  double ate_rmse_before_m = 0.0, ate_rmse_after_m = 0.0;
  double last_camera_before_m = 0.0, last_camera_after_m = 0.0;
  std::string frame;  // "robot" or "camera" (EvalOptions::ResolvedFrame)
  Json ToJson() const;
};

// Writes `png_path`; returns the errors when ground truth is given (gt_path non-empty; `eval`
// then says how it is read and compared).
std::optional<BeforeAfterErrors> CompareBeforeAfter(const Trajectory& before, const Trajectory& after,
                                                    const std::string& gt_path, const EvalOptions& eval,
                                                    const std::string& png_path);

}  // namespace vismap
