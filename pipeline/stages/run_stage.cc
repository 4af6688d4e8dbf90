#include "pipeline/stages/run_stage.h"

#include <exception>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "datasets/dataset.h"
#include "evaluation/eval_stage.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/core/version.h"
#include "pipeline/stages/features_feed.h"
#include "pipeline/stages/features_stage.h"
#include "pipeline/stages/input_hash.h"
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

// The features stage on worker threads and the track stage on this one, frame i tracked
// while i+1.. are computed (issue 12). The tracker reads what the features stage writes, so
// the bytes are those of the sequential path (run_pipelined_test).
TrackStageResult TrackBesideFeatures(const std::string& descriptor, const std::string& run_dir,
                                     const stages::FeaturesStageOptions& features, TrackStageInputs* track) {
  {
    const std::unique_ptr<StereoDataset> dataset = OpenDataset(descriptor, features.segment);
    track->features_manifest_hash =
        stages::ManifestContentHash(stages::WantedFeaturesManifest(descriptor, *dataset, features));
  }
  // 8 frames ahead: enough to ride out a keyframe's local BA (tens of ms) at a few MB.
  stages::FeaturesFeed feed(8);
  track->features_feed = &feed;
  std::exception_ptr features_failure;
  std::thread producer([&] {
    try {
      const stages::FeaturesStageSummary s = RunFeaturesStage(descriptor, run_dir, features, &feed);
      if (!s.completed && !feed.cancelled()) throw std::logic_error("features stage stopped early");
    } catch (...) {
      features_failure = std::current_exception();
      feed.Fail(features_failure);
    }
  });
  TrackStageResult tracked;
  try {
    tracked = RunTrackStage(*track);
  } catch (...) {
    feed.Cancel();
    producer.join();
    throw;
  }
  feed.Detach();  // a skipped track stage took nothing: the features stage finishes alone
  producer.join();
  if (features_failure) std::rethrow_exception(features_failure);
  return tracked;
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

    TrackStageInputs track;
    track.dataset_descriptor = in.dataset_descriptor;
    track.segment = in.segment;
    track.variant = variant;
    track.run_dir = in.out_dir;
    track.force = in.force;
    track.max_frames = in.max_frames;
    track.threads = in.threads;
    track.keep_map = variant.full_ba_given || variant.loops.enabled;
    TrackStageResult tracked;
    if (in.threads == 1 || stages::FeaturesStageUpToDate(in.dataset_descriptor, in.out_dir, features)) {
      const stages::FeaturesStageSummary extracted = RunFeaturesStage(in.dataset_descriptor, in.out_dir, features);
      stages["features"] = extracted.skipped ? "skipped (manifest matches)" : "done";
      tracked = RunTrackStage(track);
    } else {
      tracked = TrackBesideFeatures(in.dataset_descriptor, in.out_dir, features, &track);
      stages["features"] = "done (beside the track stage)";
    }
    stages["track"] = tracked.skipped ? "skipped (manifest matches)" : "done";
    const bool online_loops = variant.loops.enabled && variant.loops.online.enabled &&
                              std::filesystem::exists(in.out_dir + "/loop_candidates/manifest.json");
    if (online_loops) {
      stages["loops"] = "online (written by the track stage)";
    } else if (variant.loops.enabled) {
      LoopsStageInputs loops;
      loops.run_dir = in.out_dir;
      loops.options = variant.loops;
      loops.force = in.force;
      loops.threads = in.threads;
      stages["loops"] = RunLoopsStage(loops, tracked.map ? &*tracked.map : nullptr).skipped
                            ? "skipped (manifest matches)"
                            : "done";
    }

    FullBaStageInputs full_ba;
    full_ba.run_dir = in.out_dir;
    full_ba.options = variant.full_ba;
    full_ba.force = in.force;
    full_ba.eval = variant.eval;
    full_ba.eval_json = variant.eval_json;
    full_ba.align_override = in.align;
    full_ba.threads = in.threads;
    const std::string result_dir =
        RunFullBaStep(full_ba, variant.full_ba_given, &stages, std::move(tracked.map));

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
