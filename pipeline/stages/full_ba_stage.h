// The `ba` stage (DESIGN.md stage 5; thesis §5.4.2, Fig. 5.9): loop correction of a finished
// run. Reads RUN/local_ba/ (map.bin, frame_anchors.csv, the manifest's dataset) and
// RUN/loop_candidates/loops.json (the `loops` stage, loop_types.h); per accepted loop, in the
// file's order, merges the duplicate map points and drops the end keyframes' outlier
// measurements (loop/duplicate_merge.h); then initializes by the pose graph over all
// keyframes with every loop as an edge (loop/pose_graph.h) and runs full-loop least-squares
// BA (loop/full_ba.h). Writes
//   RUN/full_ba/  trajectory_keyframes.tum, trajectory_frames.tum (each frame follows its
//                 reference keyframe), map.ply, map.bin, loop_correction.csv (one row per
//                 loop), last_camera.png (before/after top view, Fig. 6.17; against the ground
//                 truth when the dataset has one) and manifest.json: counts (map_points as
//                 local_ba/ counts them, map_points_before, merged_duplicates, outliers_removed,
//                 iterations, ...), timings, and with ground truth the mean ATE and the last
//                 camera's error before and after.
// A run without accepted loops gets the local-BA result unchanged (and a note). Resumable:
// skipped when the manifest's configuration and input hashes (local_ba/manifest.json,
// loops.json, odometry_factors.csv when used, the completed evaluation options) match. Deterministic (one
// thread throughout).
#pragma once

#include <optional>
#include <string>

#include "evaluation/eval_stage.h"
#include "pipeline/core/config.h"
#include "pipeline/loop/duplicate_merge.h"
#include "pipeline/loop/full_ba.h"
#include "pipeline/loop/pose_graph.h"

namespace vismap {

// The variant's "full_ba" object: {"merge": {...}, "pose_graph": {...}, "ba": {...}}.
struct FullBaStageOptions {
  loop::DuplicateMergeOptions merge;
  bool pose_graph_init = true;  // false: full BA starts from the drifted map (the thesis)
  loop::PoseGraphOptions pose_graph;
  loop::FullBaOptions ba;
  // Adds local_ba/odometry_factors.csv's relative-pose factors (the odometry-factor fusion
  // variant, fusion/odometry_factors.h) to the full BA, weighted as in local BA; a run without
  // factors is unaffected. JSON: "ba": {"odometry_factors": true}.
  bool odometry_factors = true;
  Json ToJson() const;
  void FromJson(const Json& j, const std::string& source);  // InputError on unknown keys / bad values
};

struct FullBaStageInputs {
  std::string run_dir;
  FullBaStageOptions options;
  bool force = false;
  // How the before/after figures are compared with the ground truth: a variant's "eval" object
  // (parsed, and as given), completed against the run's dataset exactly as `vismap run`
  // completes it (run_eval_options.h), so the manifest's ATE and RUN/eval/ agree.
  EvalOptions eval;
  Json eval_json = Json::object();
  std::string align_override;
  int threads = 0;  // the schur_lm solver's evaluations on this many (0: all cores); the same bytes
};

struct FullBaStageResult {
  bool skipped = false;
  std::string dir;  // RUN/full_ba
  Json counts;
};

// `local_ba_map`: RUN/local_ba/map.bin's map already in memory (`vismap run` hands over the
// track stage's, TrackStageResult::map), else the stage reads the file.
FullBaStageResult RunFullBaStage(const FullBaStageInputs& in,
                                 std::optional<frontend::Map> local_ba_map = std::nullopt);

// For `vismap run` after the loops stage: runs the stage when `enabled` (the variant has a
// "full_ba" object), records it in `stages`, and returns the folder whose
// trajectory_frames.tum is the run's result: RUN/full_ba when the stage ran, else
// RUN/local_ba (a full_ba/ left by another variant is not this run's result).
std::string RunFullBaStep(const FullBaStageInputs& in, bool enabled, Json* stages,
                          std::optional<frontend::Map> local_ba_map = std::nullopt);

}  // namespace vismap
