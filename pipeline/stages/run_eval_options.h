// The evaluation `vismap run` performs (pipeline/stages/run_stage.h): the variant's "eval"
// object, completed by the dataset. One function, so tests can feed the ground truth's own
// camera poses through exactly this path (issue 11: the evaluation's floor must be ~0).
//
//  - formats: the dataset's ground-truth format, TUM for the estimate;
//  - "align" and "plane_fit" the variant's "eval" object does not set: sim3 for 3-D ground truth
//    (KITTI), se2 with the plane fit of §6.1 for planar ground truth (Rawseeds, the presets);
//  - the compared point: when the ground truth is of the robot, robot_from_est =
//    robot_from_gt⁻¹ · robot_from_left from the descriptor, so the variant's "frame" (default
//    "auto") compares the robot centre; "frame": "camera" keeps the thesis's camera centre;
//  - `align_override` (run --align) replaces the alignment when not empty.
#pragma once

#include <optional>
#include <string>

#include "datasets/dataset.h"
#include "evaluation/eval_stage.h"
#include "pipeline/stages/variant.h"

namespace vismap {

// InputError naming the variant when the completed options do not check.
EvalOptions RunEvalOptions(const Variant& variant, const StereoDataset& dataset,
                           const std::string& align_override);

// The same completion for a stage that has no Variant (the `ba` stage): `eval` and `eval_json`
// are a variant's "eval" object parsed and as given (defaults and {} when there is none);
// `source` names it in errors.
EvalOptions CompleteEvalOptions(EvalOptions eval, const Json& eval_json, const StereoDataset& dataset,
                                const std::string& align_override, const std::string& source);

// The same from the ground truth's format and the estimate's body in the ground truth's frame
// (null: not of the robot, or unknown — the camera centre is compared).
EvalOptions CompleteEvalOptions(EvalOptions eval, const Json& eval_json, const std::string& gt_format,
                                const std::optional<Rigid3d>& robot_from_est,
                                const std::string& align_override, const std::string& source);

}  // namespace vismap
