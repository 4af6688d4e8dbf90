// The `eval` stage: a trajectory file against a ground-truth file -> eval/ folder with
// metrics.json, the aligned trajectory, per-sample errors, and the effective configuration.
// This is what `vismap eval` and `vismap run` call.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "evaluation/evaluate.h"
#include "pipeline/core/config.h"
#include "pipeline/core/geometry.h"

namespace vismap {

struct EvalOptions {
  std::string est_format = "tum";      // tum | kitti | rawseeds
  std::string gt_format = "rawseeds";  // rawseeds | tum | kitti | euroc | gps
  std::string align = "se2";           // se2 | se3 | sim3 | none
  bool plane_fit = false;              // fit a plane to the estimated centres first (thesis §6.1)
  // Which point of the estimate is compared with the ground truth (issue 11):
  //  "robot":  the estimate composed with robot_from_est⁻¹, i.e. moved to the point the ground
  //            truth describes (the Rawseeds robot centre), before the plane fit; the plane fit
  //            then takes the robot's axes (x forward, z up). Needs robot_from_est and a 3-D
  //            estimate.
  //  "camera": the estimate's own centres as they are: the thesis's comparison of the left
  //            camera's centre with the robot's ground truth (§6.1), which leaves the lever arm
  //            robot_from_left in the error (4-7 cm on the synthetic presets).
  //  "auto":   "robot" when robot_from_est is given and the estimate is 3-D, else "camera".
  std::string frame = "auto";
  // The estimate's body (vismap: the left camera) in the frame of the point the ground truth
  // describes; `vismap run` takes it from the descriptor (robot_from_gt⁻¹ · robot_from_left)
  // when the dataset's ground truth is of the robot. JSON: null or {translation, quaternion_xyzw}.
  std::optional<Rigid3d> robot_from_est;
  double t_start = -1e300;  // evaluate only ground truth inside [t_start, t_end]
  double t_end = 1e300;
  double max_gap = 0.0;        // > 0: skip GT times farther than this from an estimate [s]
  std::string relations_path;  // Rawseeds .relations file for RPE (optional)
  std::vector<double> rpe_lengths = {100, 200, 300, 400, 500, 600, 700, 800};  // KITTI RPE [m]
  double est_rate_hz = 10.0;   // KITTI estimate without a times file
  std::string est_times_path;  // KITTI times.txt for the estimate (optional)
  double gt_rate_hz = 10.0;    // KITTI ground truth without a times file
  std::string gt_times_path;
  int histogram_bins = 20;
  double length_max_gap_s = 30.0;  // a longer time gap between matches splits the length sum

  Json ToJson() const;
  void FromJson(const Json& j, const std::string& source);
  // Returns false and names the bad field.
  bool Check(std::string* error) const;
  // "robot" or "camera": what `frame` means for an estimate that is (not) planar.
  std::string ResolvedFrame(bool planar_estimate) const;
};

// The comparison RunEval makes, in memory (no files): the compared frame resolved ("robot" or
// "camera", written to *frame), the estimate composed with robot_from_est⁻¹ when it is the robot,
// then aligned and evaluated. `est_name` names the estimate in errors. Used wherever a stage
// reports an error against ground truth (the `ba` stage's before/after), so every figure of a
// run is made by one rule.
EvaluationResult EvaluateAgainstGroundTruth(const Trajectory& est, const Trajectory& gt,
                                            const EvalOptions& options, const std::string& est_name,
                                            const std::vector<Relation>* relations, std::string* frame);

// Runs the evaluation and writes out_dir atomically (nothing is left on error).
// Returns metrics.json's content. Throws InputError on bad input.
Json RunEval(const std::string& est_path, const std::string& gt_path, const EvalOptions& options,
             const std::string& out_dir);

}  // namespace vismap
