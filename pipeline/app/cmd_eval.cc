// vismap eval: one trajectory against ground truth (evaluation/eval_stage.h).
#include <cmath>
#include <cstdio>
#include <memory>

#include "datasets/dataset.h"
#include "evaluation/eval_stage.h"
#include "pipeline/app/commands.h"
#include "pipeline/core/config.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/core/output_folder.h"

namespace vismap::app {
namespace {

struct EvalArgs {
  std::string est, gt, out, config;
  std::string est_format, gt_format, align, frame, dataset;
  std::vector<double> robot_from_est;
  bool plane_fit = false, overwrite = false;
  double t_start = 0, t_end = 0, max_gap = 0;
  std::string relations, est_times, gt_times;
  double est_rate = 0, gt_rate = 0;
  std::vector<double> rpe_lengths;
};

void Register(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* sub = app.add_subcommand("eval", "Evaluate a trajectory against ground truth (ATE, RPE, lengths)");
  sub->footer(
      "Writes: --out/ (replaced as a whole):\n"
      "  metrics.json          ATE, RPE, lengths, planarity, alignment, histogram\n"
      "  errors.csv            per matched sample: time, ground truth, aligned estimate, error\n"
      "  aligned_estimate.tum  the estimate after the alignment\n"
      "  config.json           the effective options (--config takes the same keys)\n"
      "  manifest.json");
  sub->add_option("--est", args->est, "Estimated trajectory file")->required();
  sub->add_option("--est-format", args->est_format, "tum | kitti | rawseeds (default tum)");
  sub->add_option("--gt", args->gt, "Ground-truth file (default: the --dataset's)");
  sub->add_option("--gt-format", args->gt_format, "rawseeds | tum | kitti | euroc | gps (default rawseeds)");
  sub->add_option("--align", args->align, "se2 | se3 | sim3 | none (default se2, as the Rawseeds toolkit)");
  sub->add_option(
      "--frame", args->frame,
      "robot | camera | auto: compare the robot centre (the estimate composed with robot_from_est^-1) "
      "or the estimate's own centres (thesis 6.1); auto = robot when an extrinsic is given (default)");
  sub->add_option("--robot-from-est", args->robot_from_est,
                  "The estimate's body in the ground truth's robot frame: tx ty tz qx qy qz qw")
      ->expected(7);
  sub->add_option("--dataset", args->dataset,
                  "Descriptor JSON: robot_from_est from its robot_from_left (when its ground truth is of the "
                  "robot), and its ground truth when --gt is not given");
  sub->add_flag("--plane-fit", args->plane_fit, "Fit a plane to the estimated centres and evaluate in it (thesis 6.1)");
  auto* ts = sub->add_option("--t-start", args->t_start, "Evaluate ground truth from this time [s]");
  auto* te = sub->add_option("--t-end", args->t_end, "Evaluate ground truth up to this time [s]");
  auto* mg = sub->add_option("--max-gap", args->max_gap, "Skip GT times whose bracketing estimates are further apart [s]");
  sub->add_option("--relations", args->relations, "Rawseeds .relations file for the RPE");
  sub->add_option("--rpe-lengths", args->rpe_lengths, "Segment lengths of the per-distance RPE [m] (default 100..800)");
  sub->add_option("--est-times", args->est_times, "KITTI estimate: times file");
  auto* er = sub->add_option("--est-rate", args->est_rate, "KITTI estimate without times: rate [Hz] (default 10)");
  sub->add_option("--gt-times", args->gt_times, "KITTI ground truth: times file");
  auto* gr = sub->add_option("--gt-rate", args->gt_rate, "KITTI ground truth without times: rate [Hz] (default 10)");
  sub->add_option("--config", args->config, "JSON file of evaluation options (flags override it)");
  sub->add_option("--out", args->out, "Output folder (metrics.json, errors.csv, aligned_estimate.tum)")
      ->required();
  sub->add_flag("--overwrite", args->overwrite, "Replace --out even when it is not a vismap eval folder");
  sub->callback([args, ts, te, mg, er, gr] {
    CheckOutputFolder(
        {args->out,
         "eval",
         args->overwrite,
         {args->est, args->gt, args->config, args->relations, args->est_times, args->gt_times}});
    EvalOptions o;
    if (!args->config.empty()) o.FromJson(ReadJsonFile(args->config), args->config);
    if (!args->est_format.empty()) o.est_format = args->est_format;
    if (!args->gt_format.empty()) o.gt_format = args->gt_format;
    if (!args->align.empty()) o.align = args->align;
    if (!args->dataset.empty()) {
      const std::unique_ptr<StereoDataset> dataset = OpenDataset(args->dataset);
      if (dataset->ground_truth_of_robot())
        o.robot_from_est =
            dataset->robot_from_ground_truth().Inverse() * dataset->calibration().robot_from_left;
      if (args->gt.empty()) {
        if (dataset->ground_truth_path().empty())
          ThrowInputError(args->dataset, 0, "the dataset has no ground truth");
        args->gt = dataset->ground_truth_path();
        if (args->gt_format.empty()) o.gt_format = dataset->ground_truth_format();
      }
    }
    if (args->gt.empty()) throw InputError("--gt: required (or --dataset with ground truth)");
    if (!args->robot_from_est.empty()) {
      const auto& v = args->robot_from_est;
      const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
      if (!(std::abs(q.norm() - 1.0) <= 1e-3))
        throw InputError("--robot-from-est: qx qy qz qw is not a unit quaternion");
      o.robot_from_est = Rigid3d(q, Eigen::Vector3d(v[0], v[1], v[2]));
    }
    if (!args->frame.empty()) {
      if (args->frame != "robot" && args->frame != "camera" && args->frame != "auto")
        throw InputError("--frame: expected robot, camera or auto, got '" + args->frame + "'");
      o.frame = args->frame;
    }
    if (args->plane_fit) o.plane_fit = true;
    if (ts->count()) o.t_start = args->t_start;
    if (te->count()) o.t_end = args->t_end;
    if (mg->count()) o.max_gap = args->max_gap;
    if (!args->relations.empty()) o.relations_path = args->relations;
    if (!args->rpe_lengths.empty()) o.rpe_lengths = args->rpe_lengths;
    if (!args->est_times.empty()) o.est_times_path = args->est_times;
    if (er->count()) o.est_rate_hz = args->est_rate;
    if (!args->gt_times.empty()) o.gt_times_path = args->gt_times;
    if (gr->count()) o.gt_rate_hz = args->gt_rate;
    const Json m = RunEval(args->est, args->gt, o, args->out);
    if (GetVerbosity() != Verbosity::kQuiet) {
      std::printf("matched %d  ATE mean %.4f  std %.4f  rmse %.4f  median %.4f  max %.4f  [m]\n",
                  m["matched"].get<int>(), m["ate"]["mean"].get<double>(), m["ate"]["std"].get<double>(),
                  m["ate"]["rmse"].get<double>(), m["ate"]["median"].get<double>(), m["ate"]["max"].get<double>());
      std::printf("frame %s\n", m["frame"].get<std::string>().c_str());
      std::printf("length gt %.2f  est %.2f  [m]   alignment %s scale %.5f\n", m["length"]["gt"].get<double>(),
                  m["length"]["est"].get<double>(), o.align.c_str(), m["alignment"]["scale"].get<double>());
      if (m["rpe"].contains("relations"))
        std::printf("RPE relations: %d pairs  trans RMS %.4f m  heading RMS %.3f deg\n",
                    m["rpe"]["relations"]["pairs"].get<int>(), m["rpe"]["relations"]["trans_rms_m"].get<double>(),
                    m["rpe"]["relations"]["rot_rms_deg"].get<double>());
      std::printf("wrote %s/metrics.json\n", args->out.c_str());
    }
  });
}

CommandRegistrar registrar("eval", Register);

}  // namespace
}  // namespace vismap::app
