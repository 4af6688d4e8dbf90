#include "pipeline/stages/run_eval_options.h"

#include "pipeline/core/errors.h"

namespace vismap {

EvalOptions RunEvalOptions(const Variant& variant, const StereoDataset& dataset,
                           const std::string& align_override) {
  EvalOptions eval = variant.eval;
  eval.gt_format = dataset.ground_truth_format();
  eval.est_format = "tum";
  const bool planar = eval.gt_format == "rawseeds";
  if (!variant.eval_json.contains("align")) eval.align = planar ? "se2" : "sim3";
  if (!variant.eval_json.contains("plane_fit")) eval.plane_fit = planar;
  if (dataset.ground_truth_of_robot()) {
    eval.robot_from_est = dataset.robot_from_ground_truth().Inverse() * dataset.calibration().robot_from_left;
  }
  if (!align_override.empty()) eval.align = align_override;
  std::string error;
  if (!eval.Check(&error)) ThrowInputError(variant.source, 0, "eval: " + error);
  return eval;
}

}  // namespace vismap
