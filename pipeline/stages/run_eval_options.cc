#include "pipeline/stages/run_eval_options.h"

#include "pipeline/core/errors.h"

namespace vismap {

EvalOptions RunEvalOptions(const Variant& variant, const StereoDataset& dataset,
                           const std::string& align_override) {
  return CompleteEvalOptions(variant.eval, variant.eval_json, dataset, align_override, variant.source);
}

EvalOptions CompleteEvalOptions(EvalOptions eval, const Json& eval_json, const StereoDataset& dataset,
                                const std::string& align_override, const std::string& source) {
  std::optional<Rigid3d> robot_from_est;
  if (dataset.ground_truth_of_robot())
    robot_from_est = dataset.robot_from_ground_truth().Inverse() * dataset.calibration().robot_from_left;
  return CompleteEvalOptions(eval, eval_json, dataset.ground_truth_format(), robot_from_est, align_override,
                             source);
}

EvalOptions CompleteEvalOptions(EvalOptions eval, const Json& eval_json, const std::string& gt_format,
                                const std::optional<Rigid3d>& robot_from_est,
                                const std::string& align_override, const std::string& source) {
  eval.gt_format = gt_format;
  eval.est_format = "tum";
  const bool planar = eval.gt_format == "rawseeds";
  if (!eval_json.contains("align")) eval.align = planar ? "se2" : "sim3";
  if (!eval_json.contains("plane_fit")) eval.plane_fit = planar;
  if (robot_from_est) eval.robot_from_est = robot_from_est;
  if (!align_override.empty()) eval.align = align_override;
  std::string error;
  if (!eval.Check(&error)) ThrowInputError(source, 0, "eval: " + error);
  return eval;
}

}  // namespace vismap
