#include "pipeline/loop/tracker_relocalizer.h"

#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/loop/relocalizer.h"

namespace vismap::loop {

TrackerRelocalizer::TrackerRelocalizer(TrackRelocalizationOptions options) : options_(std::move(options)) {
  std::string error;
  VISMAP_CHECK(options_.Check(&error), error);
  if (options_.vocabulary_source == "file") {
    tree_ = std::make_unique<VocabularyTree>(VocabularyTree::Load(options_.vocabulary_file));
    database_ = std::make_unique<KeyframeDatabase>(tree_.get());
  }
}

std::string TrackerRelocalizer::vocabulary_source() const {
  return options_.vocabulary_source == "file" ? options_.vocabulary_file
                                              : "trained on the run's keyframes at the first loss";
}

void TrackerRelocalizer::Insert(const frontend::Map& map, frontend::KeyframeId keyframe) {
  const frontend::ImageFeatures& left = map.keyframe(keyframe).features[0];
  if (left.descriptor_size != tree_->dims() || left.descriptors.empty() || database_->Has(keyframe.value))
    return;
  database_->Add(keyframe.value,
                 tree_->Transform(left.descriptors.data(), static_cast<int>(left.keypoints.size())));
  summary_.database_keyframes = database_->size();
}

void TrackerRelocalizer::OnKeyframe(const frontend::Map& map, frontend::KeyframeId keyframe) {
  if (database_) Insert(map, keyframe);
}

void TrackerRelocalizer::Train(const frontend::Map& map) {
  const Stopwatch watch;
  database_.reset();
  tree_ = std::make_unique<VocabularyTree>(TrainOnKeyframes(map, options_.tree));
  database_ = std::make_unique<KeyframeDatabase>(tree_.get());
  for (const auto& [id, kf] : map.keyframes()) Insert(map, id);
  ++summary_.trainings;
  summary_.trained_on = static_cast<int>(map.keyframes().size());
  summary_.training_s += watch.Seconds();
  LogVerbose("relocalization: vocabulary of " + std::to_string(tree_->num_words()) + " words trained on " +
             std::to_string(summary_.trained_on) + " keyframes");
}

frontend::RelocalizationAnswer TrackerRelocalizer::Relocalize(const frontend::Map& map,
                                                              const std::vector<Eigen::Vector2d>& left_pixels,
                                                              const cv::Mat& left_descriptors) {
  ++summary_.attempts;
  frontend::RelocalizationAnswer answer;
  if (options_.vocabulary_source == "train") {
    bool has_descriptors = false;
    for (const auto& [id, kf] : map.keyframes()) has_descriptors |= !kf.features[0].descriptors.empty();
    if (!has_descriptors) {
      answer.note = "no keyframe carries SURF descriptors";
      return answer;
    }
    if (!tree_ || map.keyframes().size() >= options_.retrain_growth * summary_.trained_on) Train(map);
  }
  QueryImage query;
  if (!MakeQueryImageFromRows(*tree_, left_pixels, left_descriptors, &query)) {
    answer.note =
        "the frame has no SURF rows of the vocabulary's " + std::to_string(tree_->dims()) + " dimensions";
    return answer;
  }
  const Relocalization r = loop::Relocalize(*tree_, *database_, map, query, options_.relocalizer);
  answer.localized = r.localized;
  answer.world_from_left = r.world_from_left;
  answer.keyframe = r.keyframe;
  answer.inliers = r.inliers;
  answer.note = r.note;
  summary_.localized += r.localized;
  return answer;
}

}  // namespace vismap::loop
