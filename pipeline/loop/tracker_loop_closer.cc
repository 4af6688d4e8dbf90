#include "pipeline/loop/tracker_loop_closer.h"

#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/loop/relocalizer.h"

namespace vismap::loop {

TrackerLoopCloser::TrackerLoopCloser(LoopClosingOptions options) : options_(std::move(options)) {
  std::string error;
  VISMAP_CHECK(options_.Check(&error), error);
  if (options_.vocabulary_source == "file") {
    tree_ = std::make_unique<VocabularyTree>(VocabularyTree::Load(options_.vocabulary_file));
    detector_ = std::make_unique<LoopDetector>(tree_.get(), options_.detector);
  }
}

void TrackerLoopCloser::set_threads(int threads) {
  threads_ = threads;
  if (detector_) detector_->set_threads(threads);
}

std::string TrackerLoopCloser::vocabulary_source() const {
  return options_.vocabulary_source == "file" ? options_.vocabulary_file
                                              : "trained online on the run's keyframes";
}

void TrackerLoopCloser::Train(const frontend::Map& map) {
  const Stopwatch watch;
  auto tree = std::make_unique<VocabularyTree>(TrainOnKeyframes(map, options_.tree));
  if (!detector_) {
    detector_ = std::make_unique<LoopDetector>(tree.get(), options_.detector);
    detector_->set_threads(threads_);
    for (frontend::KeyframeId id : pending_) detector_->Insert(map, id);
    summary_.unqueried = static_cast<int>(pending_.size());
    pending_.clear();
  } else {
    detector_->Retrain(tree.get(), map);
  }
  tree_ = std::move(tree);
  ++summary_.trainings;
  summary_.trained_on = static_cast<int>(map.keyframes().size());
  summary_.training_s += watch.Seconds();
  LogVerbose("loops online: vocabulary of " + std::to_string(tree_->num_words()) + " words trained on " +
             std::to_string(summary_.trained_on) + " keyframes");
}

frontend::LoopClosure TrackerLoopCloser::OnKeyframe(frontend::KeyframeId keyframe, frontend::Map* map) {
  frontend::LoopClosure closure;
  const frontend::ImageFeatures& left = map->keyframe(keyframe).features[0];
  if (options_.vocabulary_source == "train") {
    const int keyframes = static_cast<int>(map->keyframes().size());
    const bool has_descriptors = left.descriptor_size > 0 && !left.descriptors.empty();
    if (!detector_) {
      // The keyframe enters the database when the first tree is trained (it cannot close a
      // loop before: with fewer than first_training_keyframes keyframes all are recent).
      pending_.push_back(keyframe);
      if (keyframes < options_.online.first_training_keyframes || !has_descriptors) return closure;
      pending_.pop_back();  // trained on it, and queried below
      Train(*map);
    } else if (keyframes >= options_.online.retrain_growth * summary_.trained_on) {
      Train(*map);
    }
  }
  const Stopwatch watch;
  LoopQueryResult r = detector_->AddKeyframe(*map, keyframe);
  summary_.detect_s += watch.Seconds();
  ++summary_.queried;
  if (r.accepted) {
    const Stopwatch correction;
    const Eigen::Vector3d before = map->keyframe(keyframe).world_from_left.translation;
    loops_.push_back(r.loop);
    ++summary_.accepted;
    if (options_.online.correction == "pose_graph") {
      const PoseGraphSummary graph = InitializeByPoseGraph(loops_, options_.online.pose_graph, map);
      if (!graph.success) LogWarning("loops online: the pose graph of keyframe " +
                                     std::to_string(keyframe.value) + " did not converge");
    }
    closure.closed = true;
    closure.match = r.loop.match;
    closure.inliers = r.loop.inliers;
    closure.correction_m = (map->keyframe(keyframe).world_from_left.translation - before).norm();
    summary_.max_correction_m = std::max(summary_.max_correction_m, closure.correction_m);
    summary_.correction_s += correction.Seconds();
  }
  results_.push_back(std::move(r));
  return closure;
}

frontend::RevisitAnswer TrackerLoopCloser::RevisitQuery(const frontend::Map& map, int frame_index,
                                                        const Rigid3d& world_from_left,
                                                        const std::vector<Eigen::Vector2d>& left_pixels,
                                                        const cv::Mat& left_descriptors) {
  frontend::RevisitAnswer answer;
  if (!detector_) return answer;  // no tree yet (cannot happen on map reuse: a loop was closed)
  const Stopwatch watch;
  QueryImage query;
  if (MakeQueryImageFromRows(*tree_, left_pixels, left_descriptors, &query)) {
    const LoopQueryResult r = detector_->Probe(map, query, frame_index, world_from_left);
    answer.loop = r.accepted;
    answer.match = r.loop.match;
    answer.inliers = r.loop.inliers;
    ++summary_.revisit_queries;
    summary_.revisit_loops += r.accepted;
    LogVerbose("frame " + std::to_string(frame_index) + ": revisit query, " + std::to_string(r.old_verified) +
               " verified old keyframes: " + r.verdict);
  }
  summary_.revisit_s += watch.Seconds();
  return answer;
}

}  // namespace vismap::loop
