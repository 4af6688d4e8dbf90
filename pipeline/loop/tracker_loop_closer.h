// The tracker's loop-closing hook (frontend/loop_closing_hook.h) on the vocabulary tree
// (thesis §5.4.1: "each time a new keyframe is stored, the vocabulary tree is updated and a
// query for the nearest neighbors is performed"): every new keyframe goes to a LoopDetector
// (loop_detector.h: query, SURF verification, the K_B heuristics, insert); an accepted loop is
// corrected at once by a pose graph over the keyframe chain and every loop accepted so far
// (pose_graph.h; the points move with their source keyframes), so the new keyframe sits at its
// pose measured against the old place and the tracker's map reuse (§6.8) finds the old points
// where it looks. The track stage builds it when the variant's "loops.online" is enabled and
// writes RUN/loop_candidates/ from its queries (loops_stage.h's files).
//
//   TrackerLoopCloser closer(variant.loops);        // "file": the tree is loaded here
//   tracker.SetLoopClosingHook(&closer, variant.loops.online.map_reuse);
//   ... closer.results(), closer.accepted_loops(), closer.summary() after the run
// RevisitQuery (a frame on map reuse that is no keyframe): LoopDetector::Probe with the current
// tree, nothing inserted; when it would close a loop the tracker makes the frame a keyframe and
// OnKeyframe queries it again (the same descriptors and database: the same answer) and accepts.
// Vocabulary "train": the keyframes are recorded until first_training_keyframes exist, then a
// tree is trained on them (seeded: deterministic) and they enter the database unqueried; the
// tree is retrained when the keyframes have grown retrain_growth times (the database rebuilt).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "pipeline/frontend/loop_closing_hook.h"
#include "pipeline/loop/loop_detector.h"
#include "pipeline/loop/loop_options.h"
#include "pipeline/loop/vocabulary_tree.h"

namespace vismap::loop {

struct TrackerLoopCloserSummary {
  int queried = 0;        // keyframes queried (a tree existed)
  int unqueried = 0;      // keyframes inserted before the first tree ("train")
  int accepted = 0;       // loops accepted and corrected
  int trainings = 0;
  int trained_on = 0;     // keyframes the current tree was trained on
  double training_s = 0.0, detect_s = 0.0, correction_s = 0.0;  // wall time
  double max_correction_m = 0.0;  // largest move of a query keyframe by a correction
  int revisit_queries = 0;        // frames probed on map reuse (RevisitQuery)
  int revisit_loops = 0;          // of those, answered "would close a loop"
  double revisit_s = 0.0;         // their wall time (quantization, query, verification)
};

class TrackerLoopCloser final : public frontend::LoopClosingHook {
 public:
  // InputError naming the file when the vocabulary ("file") is missing or corrupt.
  explicit TrackerLoopCloser(LoopClosingOptions options);

  frontend::LoopClosure OnKeyframe(frontend::KeyframeId keyframe, frontend::Map* map) override;
  frontend::RevisitAnswer RevisitQuery(const frontend::Map& map, int frame_index, const Rigid3d& world_from_left,
                                       const std::vector<Eigen::Vector2d>& left_pixels,
                                       const cv::Mat& left_descriptors) override;

  // Loop candidates verified on up to `threads` threads (LoopDetector::set_threads): the same bytes.
  void set_threads(int threads);

  // One result per queried keyframe, in creation order (the loops stage's `results`).
  const std::vector<LoopQueryResult>& results() const { return results_; }
  const std::vector<AcceptedLoop>& accepted_loops() const { return loops_; }
  const TrackerLoopCloserSummary& summary() const { return summary_; }
  // The tree queried last (null before the first training); "file" or the words trained.
  const VocabularyTree* tree() const { return tree_.get(); }
  std::string vocabulary_source() const;

 private:
  void Train(const frontend::Map& map);

  LoopClosingOptions options_;
  std::unique_ptr<VocabularyTree> tree_;
  std::unique_ptr<LoopDetector> detector_;
  std::vector<frontend::KeyframeId> pending_;  // "train": keyframes before the first tree
  std::vector<LoopQueryResult> results_;
  std::vector<AcceptedLoop> loops_;
  TrackerLoopCloserSummary summary_;
  int threads_ = 1;
};

}  // namespace vismap::loop
