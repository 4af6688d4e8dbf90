#include "pipeline/stages/loops_stage.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "datasets/dataset.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/hash.h"
#include "pipeline/core/log.h"
#include "pipeline/core/parallel_slices.h"
#include "pipeline/core/version.h"
#include "pipeline/loop/loop_detector.h"
#include "pipeline/loop/relocalizer.h"
#include "pipeline/stages/loops_report.h"
#include "pipeline/stages/run_dataset.h"
#include "pipeline/stages/track_outputs.h"
#include "pipeline/stages/track_stage.h"

namespace vismap {

namespace {

}  // namespace

Json LoopCandidatesConfig(const loop::LoopClosingOptions& options) {
  Json config = options.ToJson();
  config.erase("enabled");
  config.erase("online");  // the track stage's; offline detection hashes as before
  if (options.vocabulary_source == "file") config["vocabulary"].erase("tree");  // the file decides
  config["vocabulary"].erase("file");  // a path: its content is an input hash
  return config;
}

std::string stages::AddLoopTruthHash(const StereoDataset* dataset, Manifest* wanted) {
  std::string truth_path;
  if (dataset) {
    const auto poses = dataset->extra_files().find("camera_poses_tum");
    truth_path = poses != dataset->extra_files().end() ? poses->second : dataset->ground_truth_path();
    if (!truth_path.empty()) wanted->input_hashes["ground_truth"] = HashFileHex(truth_path);
  }
  return truth_path;
}

std::map<std::string, int64_t> WriteLoopCandidates(const std::string& dir, const frontend::Map& map,
                                                   const StereoDataset* dataset,
                                                   const loop::LoopClosingOptions& options,
                                                   const Manifest& wanted, const LoopCandidatesRecord& record,
                                                   Json* ground_truth) {
  const Stopwatch total;
  const std::vector<loop::LoopQueryResult>& results = *record.results;
  std::string truth_source;
  const KeyframeTruths truth = dataset ? TrueKeyframePoses(*dataset, map, &truth_source) : KeyframeTruths();
  std::map<std::string, int64_t> counts;
  counts["keyframes"] = static_cast<int64_t>(map.keyframes().size());
  counts["accepted_loops"] = static_cast<int64_t>(record.loops->size());
  counts["candidates"] = 0;
  counts["old_verified"] = 0;
  counts["verified"] = 0;
  for (const loop::LoopQueryResult& r : results) {
    counts["candidates"] += static_cast<int64_t>(r.candidates.size());
    counts["old_verified"] += r.old_verified;
    for (const loop::LoopCandidate& c : r.candidates) counts["verified"] += c.verification.verified;
  }
  StagingDir staging(dir);
  AtomicWriteFile(staging.File("candidates.csv"),
                  CandidatesCsv(map, results, truth, options.true_max_distance_m, options.true_max_angle_deg));
  loop::WriteLoopsFile(staging.File("loops.json"), *record.loops);
  if (!cv::imwrite(staging.File("nn_matrix.png"), NeighbourMatrixImage(map, results))) {
    ThrowInputError(staging.File("nn_matrix.png"), 0, "cannot write the image");
  }
  if (record.saved_tree) record.saved_tree->Save(staging.File("vocabulary.bin"));
  if (!truth.empty()) {
    *ground_truth = EvaluateCandidates(map, results, truth, options.detector, options.true_max_distance_m,
                                       options.true_max_angle_deg);
    (*ground_truth)["source"] = truth_source;
    WriteJsonFile(staging.File("ground_truth.json"), *ground_truth);
    counts["true_accepted"] = (*ground_truth)["true_accepted"].get<int64_t>();
    counts["false_accepted"] = (*ground_truth)["false_accepted"].get<int64_t>();
  }
  Manifest m = wanted;
  m.counts = counts;
  m.timings_s = record.timings_s;
  m.timings_s["total"] = record.elapsed_s + total.Seconds();
  m.tool_version = ToolVersion();
  m.extra["config"] = options.ToJson();
  m.extra["vocabulary"] = {
      {"source", record.vocabulary_source}, {"words", record.vocabulary_words}, {"hash", record.vocabulary_hash}};
  for (const auto& [key, value] : record.extra.items()) m.extra[key] = value;
  WriteManifest(staging.path(), m);
  staging.Commit();
  return counts;
}

LoopsStageResult RunLoopsStage(const LoopsStageInputs& in, const frontend::Map* local_ba_map) {
  const Stopwatch total;
  LoopsStageResult out;
  out.dir = in.run_dir + "/loop_candidates";
  const std::string local_ba_dir = in.run_dir + "/local_ba";
  const Manifest local_ba = ReadManifest(local_ba_dir, "local_ba", kLocalBaFormatVersion);
  const std::string map_path = local_ba_dir + "/map.bin";
  loop::LoopClosingOptions options = in.options;
  if (!in.vocabulary_file.empty()) {
    options.vocabulary_source = "file";
    options.vocabulary_file = in.vocabulary_file;
  }
  std::string error;
  if (!options.Check(&error)) ThrowInputError("loops options", 0, error);
  const bool from_file = options.vocabulary_source == "file";

  std::unique_ptr<StereoDataset> dataset = OpenRunDataset(local_ba, "loops");
  const Json config = LoopCandidatesConfig(options);
  Manifest wanted;
  wanted.stage = "loop_candidates";
  wanted.format_version = kLoopCandidatesVersion;
  wanted.config_hash = HashHex(config.dump());
  wanted.input_hashes["map"] = HashFileHex(map_path);
  if (from_file) wanted.input_hashes["vocabulary"] = HashFileHex(options.vocabulary_file);
  stages::AddLoopTruthHash(dataset.get(), &wanted);
  if (!in.force && ManifestMatches(out.dir, wanted)) {
    out.skipped = true;
    out.counts = ReadManifest(out.dir, "loop_candidates", kLoopCandidatesVersion).ToJson()["counts"];
    if (std::filesystem::exists(out.dir + "/ground_truth.json"))
      out.ground_truth = ReadJsonFile(out.dir + "/ground_truth.json");
    LogInfo("loops: up to date, skipped (" + out.dir + ")");
    return out;
  }

  std::optional<frontend::Map> read;
  if (!local_ba_map) read = ReadMapBinary(map_path);
  const frontend::Map& map = local_ba_map ? *local_ba_map : *read;
  if (map.keyframes().empty())
    ThrowInputError(map_path, 0, "the map has no keyframes (nothing to detect loops in)");
  bool have_descriptors = false;
  for (const auto& [id, kf] : map.keyframes()) have_descriptors |= !kf.features[0].descriptors.empty();
  if (!have_descriptors) {
    ThrowInputError(map_path, 0,
                    "the keyframes carry no SURF descriptors (a patch-only variant): no loop detection");
  }
  Stopwatch watch;
  const loop::VocabularyTree tree = from_file ? loop::VocabularyTree::Load(options.vocabulary_file)
                                              : loop::TrainOnKeyframes(map, options.tree);
  const double vocabulary_s = watch.Seconds();
  const int dims = map.keyframes().begin()->second.features[0].descriptor_size;
  if (tree.dims() != dims) {
    ThrowInputError(from_file ? options.vocabulary_file : map_path, 0,
                    "vocabulary of " + std::to_string(tree.dims()) + "-d descriptors, the keyframes have " +
                        std::to_string(dims));
  }

  watch.Restart();
  loop::LoopDetector detector(&tree, options.detector);
  detector.set_threads(ThreadsOrAllCores(in.threads));
  std::vector<loop::LoopQueryResult> results;
  Progress progress("loops", static_cast<int64_t>(map.keyframes().size()), "keyframes");
  for (const auto& [id, kf] : map.keyframes()) {
    results.push_back(detector.AddKeyframe(map, id));
    progress.Tick();
  }
  progress.Done();
  const double detect_s = watch.Seconds();

  LoopCandidatesRecord record;
  record.results = &results;
  record.loops = &detector.accepted_loops();
  record.saved_tree = from_file ? nullptr : &tree;
  record.vocabulary_source = from_file ? options.vocabulary_file : "trained on the run's keyframes";
  record.vocabulary_hash = tree.Hash();
  record.vocabulary_words = tree.num_words();
  record.elapsed_s = total.Seconds();
  record.timings_s = {{"vocabulary", vocabulary_s},
                      {"detect", detect_s},
                      {"per_keyframe_mean", detect_s / std::max<size_t>(1, results.size())}};
  const std::map<std::string, int64_t> counts =
      WriteLoopCandidates(out.dir, map, dataset.get(), options, wanted, record, &out.ground_truth);
  out.counts = Json(counts);
  LogInfo("loops: " + std::to_string(results.size()) + " keyframes, " + std::to_string(counts.at("verified")) +
          " verified candidates, " + std::to_string(counts.at("accepted_loops")) + " accepted loops");
  return out;
}

}  // namespace vismap
