// Stage 4, `loops` (DESIGN.md; thesis §5.4.1, Fig. 5.7): loop detection over a finished map.
// Reads RUN/local_ba/map.bin (and its manifest), builds or loads the vocabulary tree, runs
// the LoopDetector (pipeline/loop/loop_detector.h) over the keyframes in creation order, and
// writes RUN/loop_candidates/:
//   candidates.csv    per keyframe its n most similar keyframes (loops_report.h columns)
//   loops.json        the accepted loops (pipeline/loop/loop_types.h), for the `ba` stage
//   nn_matrix.png     the nearest-neighbour matrix of Fig. 5.7
//   ground_truth.json precision / recall against the dataset's ground truth (when it has one):
//                     old_candidates(_true), tree_precision (before verification), old_verified(_true),
//                     precision (of the verified old candidates), revisit_queries (queries with a
//                     truly close old keyframe), revisit_queries_found (with a verified true old
//                     candidate), recall, true_accepted, false_accepted; thresholds in the variant
//   vocabulary.bin    the tree trained on the run's keyframes (source "train" only)
//   manifest.json     counts: keyframes, candidates, verified, old_verified, accepted_loops and,
//                     with ground truth, true_accepted, false_accepted; timings
// Resumable: skipped when the manifest's configuration (loop options, vocabulary source) and
// input hashes (map.bin's content, the vocabulary file's content, the ground truth file's
// content) match, unless forced. Everything is written to a staging folder first.
// Bad input: no local_ba/ (or a map without keyframes, or a missing / corrupt vocabulary) is
// an InputError naming the file.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "datasets/dataset.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/config.h"
#include "pipeline/frontend/map.h"
#include "pipeline/loop/loop_detector.h"
#include "pipeline/loop/loop_options.h"

namespace vismap {

struct LoopsStageInputs {
  std::string run_dir;
  loop::LoopClosingOptions options;
  std::string vocabulary_file;  // overrides the options' vocabulary (source "file") when not empty
  bool force = false;
  int threads = 0;  // candidates verified on this many (0: all cores); the same bytes
};

struct LoopsStageResult {
  bool skipped = false;
  std::string dir;
  Json counts;
  Json ground_truth;  // ground_truth.json's content (null without ground truth)
};

// `local_ba_map`: RUN/local_ba/map.bin's map already in memory (`vismap run` hands over the
// track stage's, TrackStageResult::map), else the stage reads the file.
LoopsStageResult RunLoopsStage(const LoopsStageInputs& inputs, const frontend::Map* local_ba_map = nullptr);

// What the stage (or the track stage's online loop closing) hands to WriteLoopCandidates.
constexpr int kLoopCandidatesVersion = 1;
struct LoopCandidatesRecord {
  const std::vector<loop::LoopQueryResult>* results = nullptr;  // per queried keyframe, in order
  const std::vector<loop::AcceptedLoop>* loops = nullptr;
  const loop::VocabularyTree* saved_tree = nullptr;  // written as vocabulary.bin when not null
  std::string vocabulary_source;
  std::string vocabulary_hash;
  int vocabulary_words = 0;
  std::map<std::string, double> timings_s;  // "total" is added
  double elapsed_s = 0.0;                   // time spent before the call (into "total")
  Json extra = Json::object();              // more manifest "extra" keys
};
// The loop options as the stage's config hash sees them (without `enabled`, `online` and the
// vocabulary file's path).
Json LoopCandidatesConfig(const loop::LoopClosingOptions& options);
// Writes `dir` (candidates.csv, loops.json, nn_matrix.png, [vocabulary.bin], [ground_truth.json],
// manifest.json = `wanted` plus counts) through a staging folder; returns the counts and sets
// *ground_truth (null without ground truth).
std::map<std::string, int64_t> WriteLoopCandidates(const std::string& dir, const frontend::Map& map,
                                                   const StereoDataset* dataset,
                                                   const loop::LoopClosingOptions& options,
                                                   const Manifest& wanted, const LoopCandidatesRecord& record,
                                                   Json* ground_truth);
namespace stages {
// Adds the content hash of the dataset's true camera poses (or its ground truth) to
// wanted->input_hashes["ground_truth"]; returns the file ("" when none or no dataset).
std::string AddLoopTruthHash(const StereoDataset* dataset, Manifest* wanted);
}  // namespace stages

}  // namespace vismap
