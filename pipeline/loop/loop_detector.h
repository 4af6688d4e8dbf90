// Loop detection (thesis §5.4.1, Fig. 5.7): at each new keyframe, query the vocabulary tree for
// the n most similar keyframes, SURF-verify them (surf_verification.h), split the verified ones
// into recent keyframes and old ones (K_B), and accept a loop when K_B passes the heuristics:
// enough frames, lying close together.
//
//   LoopDetector detector(&tree, LoopDetectorOptions());
//   for each keyframe id, in creation order:                   // offline over a finished map,
//     LoopQueryResult r = detector.AddKeyframe(map, id);        // or online after each new keyframe
//     if (r.accepted) use r.loop (loop_types.h: match_from_query, inlier matches)
// AddKeyframe queries the database first and inserts the keyframe afterwards, so a keyframe
// never finds itself. The map must hold the keyframe (its left features: keypoints and SURF
// descriptors, `features[kLeft]`) and the candidates' map points; nothing in the map is changed.
//
// Heuristics on K_B (ours where the thesis says "e.g."): the verified old candidates are split
// into groups of consecutive keyframe ids (gaps <= max_group_gap); the group with the most
// members (ties: the most inliers) must hold at least min_old_frames keyframes whose camera
// centres lie within max_group_spread_m of its best member. The best member (most inliers) is
// the loop's match. After an accepted loop, the next one is accepted only min_loop_separation
// keyframes later (the keyframes right after a loop close the same loop again).
//
// Counted in frames and metres too (online map reuse makes almost no keyframes on a lap driven
// again, so a keyframe count stands still there): with recent_frames > 0 a candidate is recent
// only when it is also fewer than recent_frames frames before the query; with
// min_loop_separation_m > 0 a loop is held back only while the query's camera centre is also
// within that distance of the last loop's query keyframe (map frame).
// Probe (online, a frame that is no keyframe) evaluates a query as if the frame were the next
// keyframe, without inserting anything.
#pragma once

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "pipeline/core/config.h"
#include "pipeline/frontend/map.h"
#include "pipeline/loop/keyframe_database.h"
#include "pipeline/loop/loop_types.h"
#include "pipeline/loop/surf_verification.h"
#include "pipeline/loop/vocabulary_tree.h"

namespace vismap::loop {

struct LoopDetectorOptions {
  int neighbours = 8;         // n: most similar keyframes per query
  int skip_latest = 1;        // the query's last predecessors are not candidates at all
  int recent_keyframes = 30;  // a candidate fewer ids than this before the query is "recent"
  double min_score = 0.0;     // candidates scoring below this are not verified
  VerificationOptions verification;
  int min_old_frames = 2;           // K_B heuristic: verified old keyframes in the best group
  int max_group_gap = 5;            // keyframe-id gap that still joins a group
  double max_group_spread_m = 3.0;  // group centres within this of the best member [m, map frame]
  int min_loop_separation = 10;     // keyframes between two accepted loops
  int recent_frames = 0;               // > 0: a recent candidate is also this few frames back
  double min_loop_separation_m = 0.0;  // > 0: or this far from the last loop's query [m, map]

  bool Check(std::string* error) const;
  static LoopDetectorOptions FromJson(JsonFields fields);
  Json ToJson() const;
};

struct LoopCandidate {
  frontend::KeyframeId keyframe;
  double score = 0.0;
  bool recent = false;
  Verification verification;  // not run (matches 0) when the score is below min_score
};

struct LoopQueryResult {
  frontend::KeyframeId query;
  std::vector<LoopCandidate> candidates;  // best score first
  int old_verified = 0;                   // |K_B|
  int group_size = 0;                     // members of K_B's best group
  double group_spread_m = 0.0;
  bool accepted = false;
  std::string verdict;   // why (not) accepted, for candidates.csv
  AcceptedLoop loop;     // when accepted
  double seconds = 0.0;  // query + verification + insert, wall time
};

class LoopDetector {
 public:
  // `tree` must outlive the detector. VISMAP_CHECK: options valid.
  LoopDetector(const VocabularyTree* tree, LoopDetectorOptions options);

  LoopQueryResult AddKeyframe(const frontend::Map& map, frontend::KeyframeId keyframe);
  // The query of a frame that is not (yet) a keyframe, as AddKeyframe would answer it were the
  // frame the next keyframe (`frame_index` its frame); nothing is inserted or remembered, the
  // result's `query` is invalid. The frame's left keypoints and SURF rows in `query`.
  // `world_from_left`: the frame's pose in the map.
  LoopQueryResult Probe(const frontend::Map& map, const QueryImage& query, int frame_index,
                        const Rigid3d& world_from_left) const;
  // Inserts a keyframe without querying (online, before a tree existed): it can be a
  // candidate of later queries and counts in the recent/old split as if it had been queried.
  void Insert(const frontend::Map& map, frontend::KeyframeId keyframe);
  // A new tree (online retraining): the database is rebuilt with every keyframe inserted so
  // far, in insertion order, from its descriptors in `map`; accepted loops and the loop
  // separation are kept. `tree` must outlive the detector.
  void Retrain(const VocabularyTree* tree, const frontend::Map& map);

  // Candidates verified on up to `threads` threads, each into its own slot: the same results for
  // any count (each RANSAC seeds its own thread's generator, coarse_pose.cc).
  void set_threads(int threads) { threads_ = std::max(1, threads); }

  const std::vector<AcceptedLoop>& accepted_loops() const { return accepted_; }
  const KeyframeDatabase& database() const { return database_; }
  const LoopDetectorOptions& options() const { return options_; }

 private:
  LoopQueryResult Evaluate(const frontend::Map& map, const QueryImage& query, int frame_index,
                           const Eigen::Vector3d& centre) const;
  void ApplyHeuristics(const frontend::Map& map, const Eigen::Vector3d& centre, LoopQueryResult* result) const;

  const VocabularyTree* tree_;
  LoopDetectorOptions options_;
  KeyframeDatabase database_;
  std::vector<AcceptedLoop> accepted_;
  int64_t inserted_ = 0;                 // keyframes added so far (their order index)
  std::map<int64_t, int64_t> order_of_;  // keyframe id -> insertion index
  int64_t last_loop_order_ = -1;
  frontend::KeyframeId last_loop_query_;  // the last accepted loop's query keyframe
  int threads_ = 1;
};

}  // namespace vismap::loop
