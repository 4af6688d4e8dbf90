#include "evaluation/eval_stage.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "evaluation/evaluate.h"
#include "evaluation/trajectory_io.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/hash.h"
#include "pipeline/core/log.h"
#include "pipeline/core/output_folder.h"
#include "pipeline/core/rigid_json.h"
#include "pipeline/core/version.h"

namespace vismap {

static constexpr int kEvalFormatVersion = 1;

Json EvalOptions::ToJson() const {
  Json j;
  j["est_format"] = est_format;
  j["gt_format"] = gt_format;
  j["align"] = align;
  j["plane_fit"] = plane_fit;
  j["frame"] = frame;
  j["robot_from_est"] = robot_from_est ? WriteRigid(*robot_from_est) : Json(nullptr);
  // Open bounds are written as null (JSON has no infinity).
  j["t_start"] = t_start > -1e299 ? Json(t_start) : Json(nullptr);
  j["t_end"] = t_end < 1e299 ? Json(t_end) : Json(nullptr);
  j["max_gap"] = max_gap;
  j["relations_path"] = relations_path;
  j["rpe_lengths"] = rpe_lengths;
  j["est_rate_hz"] = est_rate_hz;
  j["est_times_path"] = est_times_path;
  j["gt_rate_hz"] = gt_rate_hz;
  j["gt_times_path"] = gt_times_path;
  j["histogram_bins"] = histogram_bins;
  j["length_max_gap_s"] = length_max_gap_s;
  return j;
}

void EvalOptions::FromJson(const Json& j, const std::string& source) {
  JsonFields f(j, source);
  f.ReadChoice("est_format", {"tum", "kitti", "rawseeds"}, &est_format);
  f.ReadChoice("gt_format", {"rawseeds", "tum", "kitti", "euroc", "gps"}, &gt_format);
  f.ReadChoice("align", {"se2", "se3", "sim3", "none"}, &align);
  f.Read("plane_fit", &plane_fit);
  f.ReadChoice("frame", {"auto", "robot", "camera"}, &frame);
  if (!f.IsNull("robot_from_est") && f.Has("robot_from_est"))
    robot_from_est = ReadRigid(f.Object("robot_from_est"));
  for (auto [key, value] : {std::pair<const char*, double*>{"t_start", &t_start}, {"t_end", &t_end}}) {
    if (!f.IsNull(key)) f.Read(key, value);  // null means an open bound
  }
  f.Read("max_gap", &max_gap);
  f.Read("relations_path", &relations_path);
  f.Read("rpe_lengths", &rpe_lengths);
  f.Read("est_rate_hz", &est_rate_hz);
  f.Read("est_times_path", &est_times_path);
  f.Read("gt_rate_hz", &gt_rate_hz);
  f.Read("gt_times_path", &gt_times_path);
  f.Read("histogram_bins", &histogram_bins);
  f.Read("length_max_gap_s", &length_max_gap_s);
  f.Finish();
}

bool EvalOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!(t_end > t_start)) return fail("t_end must be later than t_start");
  if (max_gap < 0) return fail("max_gap must be >= 0");
  if (!(length_max_gap_s > 0)) return fail("length_max_gap_s must be > 0");
  if (histogram_bins < 1 || histogram_bins > 10000) return fail("histogram_bins must be in 1..10000");
  for (double l : rpe_lengths)
    if (!(l > 0)) return fail("rpe_lengths must be positive");
  if (!(est_rate_hz > 0) || !(gt_rate_hz > 0)) return fail("rates must be positive");
  if (frame == "robot" && !robot_from_est)
    return fail("frame \"robot\" needs robot_from_est (the estimate's body in the robot frame)");
  return true;
}

std::string EvalOptions::ResolvedFrame(bool planar_estimate) const {
  if (frame == "auto") return robot_from_est && !planar_estimate ? "robot" : "camera";
  return frame;
}

static Json SimToJson(const Sim3d& s, const std::string& mode) {
  const Eigen::Matrix3d r = s.rotation.toRotationMatrix();
  Json rot = Json::array();
  for (int i = 0; i < 3; ++i) rot.push_back({r(i, 0), r(i, 1), r(i, 2)});
  return Json{{"mode", mode},
              {"scale", s.scale},
              {"rotation", rot},
              {"translation", {s.translation.x(), s.translation.y(), s.translation.z()}},
              {"yaw_deg", std::atan2(r(1, 0), r(0, 0)) * 180.0 / M_PI},
              {"rotation_angle_deg", RotationAngle(r) * 180.0 / M_PI}};
}

static Json MetricsJson(const EvaluationResult& r, const EvalOptions& o, const std::string& est_path,
                        const std::string& gt_path) {
  Json m;
  m["ate"] = ToJson(r.ate);
  m["matched"] = r.association.matches.size();
  m["gt_in_window"] = r.association.gt_in_window;
  m["gt_outside_estimate_span"] = r.association.outside_span;
  m["gt_skipped_by_gap"] = r.association.skipped_by_gap;
  m["length"] = {{"gt", r.length_gt},
                 {"est", r.length_est},
                 {"ratio", r.length_gt > 0 ? r.length_est / r.length_gt : 0.0},
                 {"stretches", r.length_stretches}};
  m["planarity"] = r.plane ? Json(r.plane->mean_squared_distance) : Json(nullptr);
  if (r.plane) {
    m["plane"] = {{"normal", {r.plane->normal.x(), r.plane->normal.y(), r.plane->normal.z()}},
                  {"mean_squared_distance", r.plane->mean_squared_distance},
                  {"rms_distance", r.plane->rms_distance},
                  {"max_distance", r.plane->max_distance}};
  }
  m["alignment"] = SimToJson(r.gt_from_est, o.align);
  const auto& mt = r.association.matches;
  m["time_span"] = {{"matched", {mt.front().gt.t, mt.back().gt.t}}};
  Json rpe = Json::object();
  if (r.relation_rpe) {
    const auto& q = *r.relation_rpe;
    rpe["relations"] = {{"pairs", q.pairs},
                        {"skipped", q.skipped},
                        {"trans_rms_m", q.trans_rms},
                        {"trans_mean_m", q.trans_mean},
                        {"rot_rms_deg", q.rot_rms_deg},
                        {"rot_mean_deg", q.rot_mean_deg},
                        {"trans_median_m", q.trans_median},
                        {"rot_median_deg", q.rot_median_deg}};
  }
  if (r.kitti_rpe) {
    Json segs = Json::array();
    for (const auto& s : r.kitti_rpe->segments)
      segs.push_back({{"length_m", s.length},
                      {"count", s.count},
                      {"trans_pct", s.trans_pct},
                      {"rot_deg_per_m", s.rot_deg_per_m}});
    rpe["per_distance"] = {{"segments", segs},
                           {"count", r.kitti_rpe->count},
                           {"trans_pct", r.kitti_rpe->trans_pct},
                           {"rot_deg_per_m", r.kitti_rpe->rot_deg_per_m}};
  }
  m["rpe"] = rpe;
  m["histogram"] = {{"edges", r.histogram.edges}, {"counts", r.histogram.counts}};
  m["inputs"] = {{"estimate", est_path},
                 {"ground_truth", gt_path},
                 {"est_format", o.est_format},
                 {"gt_format", o.gt_format}};
  m["notes"] = r.notes;
  m["warnings"] = r.warnings;
  return m;
}

static std::string ErrorsCsv(const EvaluationResult& r) {
  std::string out = "t,gt_x,gt_y,gt_z,est_x,est_y,est_z,error\n";
  char line[256];
  for (size_t i = 0; i < r.association.matches.size(); ++i) {
    const Match& m = r.association.matches[i];
    std::snprintf(line, sizeof(line), "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", m.gt.t, m.gt.position.x(),
                  m.gt.position.y(), m.gt.position.z(), m.est.position.x(), m.est.position.y(),
                  m.est.position.z(), r.errors[i]);
    out += line;
  }
  return out;
}

EvaluationResult EvaluateAgainstGroundTruth(const Trajectory& est, const Trajectory& gt,
                                            const EvalOptions& options, const std::string& est_name,
                                            const std::vector<Relation>* relations, std::string* frame_out) {
  // The point compared: the estimate's own body, or the ground truth's (robot) through the extrinsic.
  const std::string frame = options.ResolvedFrame(est.planar);
  if (frame == "robot" && est.planar)
    ThrowInputError(est_name, 0, "frame \"robot\" needs a 3-D estimate (a planar one has no body offset)");
  const Trajectory compared =
      frame == "robot" ? ComposeBody(est, options.robot_from_est->Inverse()) : Trajectory();

  EvaluateOptions eo;
  if (frame == "robot") {  // the robot frame: x forward, z up
    eo.est_forward_axis = Eigen::Vector3d::UnitX();
    eo.est_up_axis = Eigen::Vector3d::UnitZ();
  }
  eo.align = ParseAlignmentMode(options.align);
  eo.plane_fit = options.plane_fit;
  eo.association = {options.t_start, options.t_end, options.max_gap};
  eo.rpe_lengths = options.rpe_lengths;
  eo.histogram_bins = options.histogram_bins;
  eo.length_max_gap_s = options.length_max_gap_s;
  EvaluationResult result = Evaluate(frame == "robot" ? compared : est, gt, eo, relations);
  result.notes.insert(result.notes.begin(),
                      frame == "robot"
                          ? "estimate composed with robot_from_est^-1: the robot frame is compared"
                          : "estimate's own centres compared (camera frame, thesis 6.1)");
  *frame_out = frame;
  return result;
}

Json RunEval(const std::string& est_path, const std::string& gt_path, const EvalOptions& options,
             const std::string& out_dir) {
  std::string error;
  if (!options.Check(&error)) throw InputError("eval options: " + error);
  CheckTrajectoryFormat(options.est_format, "--est-format", false);
  CheckTrajectoryFormat(options.gt_format, "--gt-format", true);
  Stopwatch total;

  TrajectoryReadOptions est_read{options.est_format, options.est_times_path, options.est_rate_hz};
  TrajectoryReadOptions gt_read{options.gt_format, options.gt_times_path, options.gt_rate_hz};
  const Trajectory est = ReadTrajectory(est_path, est_read);
  const Trajectory gt = ReadTrajectory(gt_path, gt_read);
  std::vector<Relation> relations;
  if (!options.relations_path.empty()) relations = ReadRelations(options.relations_path);
  const double read_s = total.Seconds();
  LogVerbose("eval: " + std::to_string(est.size()) + " estimated poses from " + est_path + ", " +
             std::to_string(gt.size()) + " ground-truth poses from " + gt_path +
             (relations.empty() ? "" : ", " + std::to_string(relations.size()) + " relations"));

  Stopwatch compute;
  std::string frame;
  EvaluationResult result = EvaluateAgainstGroundTruth(
      est, gt, options, est_path, options.relations_path.empty() ? nullptr : &relations, &frame);
  const double compute_s = compute.Seconds();
  LogVerbose("eval: " + std::to_string(result.association.gt_in_window) +
             " ground-truth samples in the window, " + std::to_string(result.association.outside_span) +
             " outside the estimate's span, " + std::to_string(result.association.skipped_by_gap) +
             " skipped by max_gap, " + std::to_string(result.association.matches.size()) + " matched");
  for (const std::string& note : result.notes) LogVerbose("eval: " + note);
  for (const std::string& warning : result.warnings) LogWarning("eval: " + warning);
  // Finite inputs can still overflow (sums of squares): never write null metrics.
  bool finite = std::isfinite(result.ate.rmse) && std::isfinite(result.ate.max) &&
                std::isfinite(result.length_gt) && std::isfinite(result.length_est) &&
                std::isfinite(result.gt_from_est.scale) && result.gt_from_est.translation.allFinite();
  if (!finite)
    ThrowInputError(est_path, 0,
                    "the evaluation against " + gt_path +
                        " is not finite (coordinates too large or degenerate): no metrics written");

  Json metrics = MetricsJson(result, options, est_path, gt_path);
  metrics["frame"] = frame;
  const Json effective = options.ToJson();
  StagingDir stage(out_dir);
  WriteOwnerMarker(stage.path(), "eval");
  WriteJsonFile(stage.File("metrics.json"), metrics);
  WriteJsonFile(stage.File("config.json"), effective);
  AtomicWriteFile(stage.File("errors.csv"), ErrorsCsv(result));
  WriteTum(stage.File("aligned_estimate.tum"), result.aligned_estimate);
  Manifest manifest;
  manifest.stage = "eval";
  manifest.format_version = kEvalFormatVersion;
  manifest.config_hash = HashHex(effective.dump());
  manifest.input_hashes["estimate"] = HashFileHex(est_path);
  manifest.input_hashes["ground_truth"] = HashFileHex(gt_path);
  if (!options.relations_path.empty())
    manifest.input_hashes["relations"] = HashFileHex(options.relations_path);
  manifest.counts["estimate_poses"] = static_cast<int64_t>(est.size());
  manifest.counts["ground_truth_poses"] = static_cast<int64_t>(gt.size());
  manifest.counts["matched"] = static_cast<int64_t>(result.association.matches.size());
  manifest.timings_s["read"] = read_s;
  manifest.timings_s["evaluate"] = compute_s;
  manifest.tool_version = ToolVersion();
  WriteManifest(stage.path(), manifest);
  stage.Commit();
  return metrics;
}

}  // namespace vismap
