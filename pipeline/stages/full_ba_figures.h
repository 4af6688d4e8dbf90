// The `ba` stage's before/after comparison (thesis Fig. 6.17): both per-frame trajectories
// against the ground truth (aligned as `vismap run` aligns: SE(2) after a plane fit for
// Rawseeds-format ground truth, Sim(3) otherwise), the mean ATE and the last camera's error of
// each, and a top-view PNG (ground truth grey, before blue, after green, the last cameras
// circled). Without ground truth the PNG shows both estimates in the world frame's x-z plane
// (the first left camera's; y points down).
#pragma once

#include <optional>
#include <string>

#include "evaluation/trajectory.h"
#include "pipeline/core/config.h"

namespace vismap {

struct BeforeAfterErrors {
  double ate_mean_before_m = 0.0, ate_mean_after_m = 0.0;
  double ate_rmse_before_m = 0.0, ate_rmse_after_m = 0.0;
  double last_camera_before_m = 0.0, last_camera_after_m = 0.0;
  Json ToJson() const;
};

// Writes `png_path`; returns the errors when ground truth is given (gt_path non-empty).
std::optional<BeforeAfterErrors> CompareBeforeAfter(const Trajectory& before, const Trajectory& after,
                                                    const std::string& gt_path, const std::string& gt_format,
                                                    const std::string& png_path);

}  // namespace vismap
