#include "pipeline/stages/full_ba_stage.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "evaluation/trajectory_io.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/hash.h"
#include "pipeline/core/log.h"
#include "pipeline/core/parallel_slices.h"
#include "pipeline/core/version.h"
#include "pipeline/fusion/fusion_run.h"
#include "pipeline/loop/loop_types.h"
#include "pipeline/stages/full_ba_figures.h"
#include "pipeline/stages/run_dataset.h"
#include "pipeline/stages/run_eval_options.h"
#include "pipeline/stages/track_outputs.h"
#include "pipeline/stages/track_stage.h"

namespace vismap {

namespace {
constexpr int kFullBaVersion = 1;
}  // namespace

Json FullBaStageOptions::ToJson() const {
  Json j;
  j["merge"] = {{"end_keyframes", merge.end_keyframes},
                {"start_keyframes", merge.start_keyframes},
                {"max_descriptor_distance", merge.max_descriptor_distance},
                {"ratio", merge.ratio},
                {"max_distance_m", merge.max_distance_m}};
  j["pose_graph"] = {{"enabled", pose_graph_init},
                     {"sigma_translation_m", pose_graph.sigma_translation_m},
                     {"sigma_rotation_rad", pose_graph.sigma_rotation_rad},
                     {"loop_sigma_factor", pose_graph.loop_sigma_factor},
                     {"max_iterations", pose_graph.max_iterations}};
  j["ba"] = {{"max_iterations", ba.max_iterations},   {"function_tolerance", ba.function_tolerance},
             {"linear_solver", ba.linear_solver},     {"robust", ba.robust},
             {"remove_outliers", ba.remove_outliers}, {"odometry_factors", odometry_factors}};
  return j;
}

void FullBaStageOptions::FromJson(const Json& j, const std::string& source) {
  if (!j.is_object()) ThrowInputError(source, 0, "full_ba must be an object");
  JsonFields top(j, source, "full_ba");
  std::string comment;
  top.Read("comment", &comment);
  JsonFields m = top.Object("merge");
  m.Read("end_keyframes", &merge.end_keyframes);
  m.Read("start_keyframes", &merge.start_keyframes);
  m.Read("max_descriptor_distance", &merge.max_descriptor_distance);
  m.Read("ratio", &merge.ratio);
  m.Read("max_distance_m", &merge.max_distance_m);
  m.Finish();
  JsonFields g = top.Object("pose_graph");
  g.Read("enabled", &pose_graph_init);
  g.Read("sigma_translation_m", &pose_graph.sigma_translation_m);
  g.Read("sigma_rotation_rad", &pose_graph.sigma_rotation_rad);
  g.Read("loop_sigma_factor", &pose_graph.loop_sigma_factor);
  g.Read("max_iterations", &pose_graph.max_iterations);
  g.Finish();
  JsonFields b = top.Object("ba");
  b.Read("max_iterations", &ba.max_iterations);
  b.Read("function_tolerance", &ba.function_tolerance);
  b.ReadChoice("linear_solver", {"sparse_schur", "schur_lm", "iterative_schur", "dense_schur"},
               &ba.linear_solver);
  b.Read("robust", &ba.robust);
  b.Read("remove_outliers", &ba.remove_outliers);
  b.Read("odometry_factors", &odometry_factors);
  b.Finish();
  top.Finish();
  std::string error;
  if (!merge.Check(&error) || !pose_graph.Check(&error) || !ba.Check(&error))
    ThrowInputError(source, 0, "full_ba: " + error);
}

namespace {

// Each frame at its reference keyframe's pose in `map` (Tracker::AnchoredPose).
Trajectory FramesOf(const std::vector<FrameAnchor>& anchors, const frontend::Map& map) {
  Trajectory t;
  for (const FrameAnchor& a : anchors) {
    const bool anchored = a.reference_keyframe.valid() && map.HasKeyframe(a.reference_keyframe);
    const Rigid3d pose = anchored ? map.keyframe(a.reference_keyframe).world_from_left * a.reference_from_left
                                  : a.reference_from_left;
    PoseSample s;
    s.t = a.timestamp;
    s.position = pose.translation;
    s.rotation = pose.rotation;
    t.samples.push_back(s);
  }
  return t;
}

Trajectory KeyframesOf(const frontend::Map& map) {
  Trajectory t;
  for (const auto& [id, kf] : map.keyframes()) {
    PoseSample s;
    s.t = kf.timestamp;
    s.position = kf.world_from_left.translation;
    s.rotation = kf.world_from_left.rotation;
    t.samples.push_back(s);
  }
  return t;
}

}  // namespace

FullBaStageResult RunFullBaStage(const FullBaStageInputs& in, std::optional<frontend::Map> local_ba_map) {
  const Stopwatch total;
  FullBaStageResult out;
  out.dir = in.run_dir + "/full_ba";
  const std::string local_ba_dir = in.run_dir + "/local_ba";
  const std::string loops_path = in.run_dir + "/loop_candidates/loops.json";
  if (!std::filesystem::exists(local_ba_dir + "/manifest.json"))
    ThrowInputError(local_ba_dir + "/manifest.json", 0,
                    "no finished local BA in this run folder (run vismap track first)");
  const Manifest local_ba = ReadManifest(local_ba_dir, "local_ba", kLocalBaFormatVersion);
  if (!std::filesystem::exists(loops_path))
    ThrowInputError(loops_path, 0, "no accepted loops in this run folder (run vismap loops first)");

  Manifest wanted;
  wanted.stage = "full_ba";
  wanted.format_version = kFullBaVersion;
  wanted.config_hash = HashHex(in.options.ToJson().dump());
  wanted.input_hashes["local_ba"] = HashFileHex(local_ba_dir + "/manifest.json");
  wanted.input_hashes["loops"] = HashFileHex(loops_path);
  const std::string factors_path = local_ba_dir + "/odometry_factors.csv";
  const bool use_factors = in.options.odometry_factors && std::filesystem::exists(factors_path);
  if (use_factors) wanted.input_hashes["odometry_factors"] = HashFileHex(factors_path);
  // The ground truth and how it is compared: from the run's dataset (robot frame through its
  // extrinsics); a run folder whose descriptor cannot be opened keeps the ground truth its
  // manifest names and compares camera centres.
  const std::unique_ptr<StereoDataset> dataset = OpenRunDataset(local_ba, "ba");
  const Json recorded = local_ba.extra.contains("dataset") ? local_ba.extra["dataset"] : Json::object();
  const std::string gt_path =
      dataset ? dataset->ground_truth_path() : recorded.value("ground_truth", std::string());
  EvalOptions eval;
  if (!gt_path.empty()) {
    const std::string source = in.run_dir + " (ba)";
    eval = dataset ? CompleteEvalOptions(in.eval, in.eval_json, *dataset, in.align_override, source)
                   : CompleteEvalOptions(in.eval, in.eval_json,
                                         recorded.value("ground_truth_format", std::string()), std::nullopt,
                                         in.align_override, source);
    wanted.input_hashes["eval"] = HashHex(eval.ToJson().dump());
  }
  if (!in.force && ManifestMatches(out.dir, wanted)) {
    out.skipped = true;
    out.counts = ReadManifest(out.dir, "full_ba", kFullBaVersion).ToJson()["counts"];
    LogInfo("ba: up to date, skipped (" + out.dir + ")");
    return out;
  }
  if (std::filesystem::exists(out.dir + "/manifest.json")) {
    LogWarning(in.force ? "ba: --force, recomputing " + out.dir
                        : "ba: " + out.dir + " was made with another configuration or input; recomputing");
  }

  const std::vector<loop::AcceptedLoop> loops = loop::ReadLoopsFile(loops_path);
  frontend::Map map = local_ba_map ? std::move(*local_ba_map) : ReadMapBinary(local_ba_dir + "/map.bin");
  const std::vector<FrameAnchor> anchors = ReadFrameAnchors(local_ba_dir + "/frame_anchors.csv");
  for (size_t i = 0; i < loops.size(); ++i) {
    for (frontend::KeyframeId id : {loops[i].query, loops[i].match}) {
      if (!map.HasKeyframe(id))
        ThrowInputError(loops_path, 0,
                        "loop " + std::to_string(i) + " names keyframe " + std::to_string(id.value) +
                            ", which is not in " + local_ba_dir + "/map.bin");
    }
  }
  for (const FrameAnchor& a : anchors) {
    if (a.reference_keyframe.valid() && !map.HasKeyframe(a.reference_keyframe))
      ThrowInputError(local_ba_dir + "/frame_anchors.csv", 0,
                      "frame " + std::to_string(a.index) + " names keyframe " +
                          std::to_string(a.reference_keyframe.value) + ", which is not in map.bin");
  }
  const std::vector<frontend::RelativePoseFactor> factors =
      use_factors ? fusion::ReadOdometryFactorsCsv(factors_path, map)
                  : std::vector<frontend::RelativePoseFactor>();
  const Trajectory frames_before = FramesOf(anchors, map);
  const int64_t points_before = static_cast<int64_t>(map.points().size());
  const int64_t observations_before = map.num_observations();

  // Fig. 5.9 a-d, per loop.
  Stopwatch watch;
  std::map<std::string, int64_t> counts;
  std::ostringstream csv;
  csv << "loop,query,match,candidates,merged,rejected_shared_view,rejected_by_localization,"
         "localized_keyframes,outliers_removed,points_removed\n";
  Progress progress("ba: merge", static_cast<int64_t>(loops.size()), "loops");
  for (size_t i = 0; i < loops.size(); ++i) {
    const loop::DuplicateMergeSummary m = loop::MergeLoopDuplicates(loops[i], in.options.merge, &map);
    progress.Tick();
    char line[256];
    std::snprintf(line, sizeof(line), "%zu,%lld,%lld,%d,%d,%d,%d,%d,%d,%d\n", i,
                  static_cast<long long>(loops[i].query.value), static_cast<long long>(loops[i].match.value),
                  m.candidates, m.merged, m.rejected_shared_view, m.rejected_by_localization,
                  m.localized_keyframes, m.outliers_removed, m.points_removed);
    csv << line;
    counts["merged_duplicates"] += m.merged;
    counts["outliers_removed"] += m.outliers_removed;
    counts["localized_keyframes"] += m.localized_keyframes;
    counts["points_removed"] += m.points_removed;
  }
  progress.Done();
  const double merge_s = watch.Seconds();

  // Pose graph, then full-loop least squares BA (Fig. 5.9 e).
  watch.Restart();
  loop::PoseGraphSummary graph;
  if (!loops.empty() && in.options.pose_graph_init)
    graph = loop::InitializeByPoseGraph(loops, in.options.pose_graph, &map);
  const double pose_graph_s = watch.Seconds();
  watch.Restart();
  frontend::LocalBaSummary ba;
  if (!loops.empty())
    ba = loop::RunFullBundleAdjustment(in.options.ba, factors, &map, ThreadsOrAllCores(in.threads));
  const double full_ba_s = watch.Seconds();
  if (!loops.empty() && !ba.success)
    LogWarning("ba: the full BA did not converge to a usable solution; poses as before it");
  const Trajectory frames_after = FramesOf(anchors, map);

  counts["loops"] = static_cast<int64_t>(loops.size());
  counts["keyframes"] = static_cast<int64_t>(map.keyframes().size());
  counts["map_points"] = static_cast<int64_t>(map.points().size());
  counts["map_points_before"] = points_before;
  counts["observations"] = map.num_observations();
  counts["observations_before"] = observations_before;
  counts["iterations"] = ba.iterations;
  counts["pose_graph_iterations"] = graph.iterations;
  counts["frames"] = static_cast<int64_t>(anchors.size());
  counts["odometry_factors"] = ba.relative_pose_factors;

  Json extra;
  extra["config"] = in.options.ToJson();
  extra["pose_graph"] = {{"success", graph.success},
                         {"odometry_edges", graph.odometry_edges},
                         {"loop_edges", graph.loop_edges},
                         {"initial_cost", graph.initial_cost},
                         {"final_cost", graph.final_cost}};
  extra["full_ba"] = {{"success", ba.success},           {"points", ba.points},
                      {"observations", ba.observations}, {"initial_rms_px", ba.initial_rms_px},
                      {"final_rms_px", ba.final_rms_px}, {"initial_cost", ba.initial_cost},
                      {"final_cost", ba.final_cost}};
  if (loops.empty()) extra["note"] = "no accepted loops: the local BA result unchanged";
  extra["dataset"] = recorded;
  if (!gt_path.empty()) extra["eval"] = eval.ToJson();

  StagingDir staging(out.dir);
  AtomicWriteFile(staging.File("trajectory_frames.tum"), FormatTum(frames_after));
  AtomicWriteFile(staging.File("trajectory_keyframes.tum"), FormatTum(KeyframesOf(map)));
  AtomicWriteFile(staging.File("map.ply"), MapPly(map));
  WriteMapBinary(staging.File("map.bin"), map);
  AtomicWriteFile(staging.File("loop_correction.csv"), csv.str());
  const std::optional<BeforeAfterErrors> errors =
      CompareBeforeAfter(frames_before, frames_after, gt_path, eval, staging.File("last_camera.png"));
  if (errors) extra["ground_truth"] = errors->ToJson();
  Manifest m = wanted;
  m.counts = counts;
  m.timings_s = {
      {"merge", merge_s}, {"pose_graph", pose_graph_s}, {"full_ba", full_ba_s}, {"total", total.Seconds()}};
  m.tool_version = ToolVersion();
  m.extra = extra;
  WriteManifest(staging.path(), m);
  staging.Commit();
  out.counts = Json(counts);
  std::string line = "ba: " + std::to_string(loops.size()) + " loops, " +
                     std::to_string(counts["merged_duplicates"]) + " duplicates merged, map points " +
                     std::to_string(points_before) + " -> " + std::to_string(counts["map_points"]) + ", " +
                     std::to_string(ba.iterations) + " BA iterations";
  if (errors) {
    char e[160];
    std::snprintf(e, sizeof(e), "; mean ATE %.3f -> %.3f m, last camera %.3f -> %.3f m",
                  errors->ate_mean_before_m, errors->ate_mean_after_m, errors->last_camera_before_m,
                  errors->last_camera_after_m);
    line += e;
  }
  LogInfo(line);
  return out;
}

std::string RunFullBaStep(const FullBaStageInputs& in, bool enabled, Json* stages,
                          std::optional<frontend::Map> local_ba_map) {
  if (enabled)
    (*stages)["ba"] =
        RunFullBaStage(in, std::move(local_ba_map)).skipped ? "skipped (manifest matches)" : "done";
  return in.run_dir + (enabled ? "/full_ba" : "/local_ba");
}

}  // namespace vismap
