#include "pipeline/stages/run_stage.h"

#include <filesystem>

#include "datasets/dataset.h"
#include "evaluation/eval_stage.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/core/version.h"
#include "pipeline/stages/features_stage.h"
#include "pipeline/stages/loops_stage.h"
#include "pipeline/stages/run_eval_options.h"
#include "pipeline/stages/track_stage.h"
#include "pipeline/stages/variant.h"

namespace vismap {

namespace {

void WriteStatus(const std::string& dir, const std::string& status, const Json& stages, const RunInputs& in,
                 const std::string& error) {
  Json j;
  j["status"] = status;
  j["stages"] = stages;
  j["dataset"] = in.dataset_descriptor;
  j["segment"] = in.segment;
  j["variant"] = in.variant_path;
  j["tool_version"] = ToolVersion();
  if (!error.empty()) j["error"] = error;
  std::filesystem::create_directories(dir);
  WriteJsonFile(dir + "/run.json", j);
}

}  // namespace

Json RunPipeline(const RunInputs& in) {
  Json stages = Json::object();
  try {
    const Variant variant = LoadVariant(in.variant_path);
    stages::FeaturesStageOptions features;
    features.features = variant.features;
    features.segment = in.segment;
    features.force = in.force;
    features.max_frames = in.max_frames;  // only the frames the track stage reads
    features.threads = in.threads;
    const stages::FeaturesStageSummary extracted =
        RunFeaturesStage(in.dataset_descriptor, in.out_dir, features);
    stages["features"] = extracted.skipped ? "skipped (manifest matches)" : "done";

    TrackStageInputs track;
    track.dataset_descriptor = in.dataset_descriptor;
    track.segment = in.segment;
    track.variant = variant;
    track.run_dir = in.out_dir;
    track.force = in.force;
    track.max_frames = in.max_frames;
    const TrackStageResult tracked = RunTrackStage(track);
    stages["track"] = tracked.skipped ? "skipped (manifest matches)" : "done";
    if (variant.loops.enabled) {
      LoopsStageInputs loops;
      loops.run_dir = in.out_dir;
      loops.options = variant.loops;
      loops.force = in.force;
      stages["loops"] = RunLoopsStage(loops).skipped ? "skipped (manifest matches)" : "done";
    }

    FullBaStageInputs full_ba;
    full_ba.run_dir = in.out_dir;
    full_ba.options = variant.full_ba;
    full_ba.force = in.force;
    full_ba.eval = variant.eval;
    full_ba.eval_json = variant.eval_json;
    full_ba.align_override = in.align;
    const std::string result_dir = RunFullBaStep(full_ba, variant.full_ba_given, &stages);

    const std::unique_ptr<StereoDataset> dataset = OpenDataset(in.dataset_descriptor, in.segment);
    Json metrics;
    if (dataset->ground_truth_path().empty()) {
      stages["eval"] = "no ground truth";
    } else {
      const EvalOptions eval = RunEvalOptions(variant, *dataset, in.align);
      metrics = RunEval(result_dir + "/trajectory_frames.tum", dataset->ground_truth_path(), eval,
                        in.out_dir + "/eval");
      stages["eval"] = "done";
    }
    WriteStatus(in.out_dir, "Done", stages, in, "");
    return metrics;
  } catch (const std::exception& e) {
    WriteStatus(in.out_dir, "Failed", stages, in, e.what());
    throw;
  }
}

}  // namespace vismap
