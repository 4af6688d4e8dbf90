// The tracker's relocalization hook (frontend/relocalization_hook.h) on the vocabulary tree
// (thesis §4.3): a lost frame's left SURF rows are quantized, the image database of the
// keyframes queried for the `candidates` most similar ones, each SURF-verified against its map
// points (P3P-RANSAC + Tukey, surf_verification.h) and the one with the most inliers gives the
// pose (relocalizer.h). The track stage builds it when the variant's "relocalization" object is
// enabled (relocalization_options.h says where the tree comes from).
//
//   TrackerRelocalizer relocalizer(options);         // "file": the tree is loaded here
//   tracker.SetRelocalizationHook(&relocalizer);
//   ... relocalizer.summary() after the run
// Keyframes enter the database as they are made (OnKeyframe) once a tree exists; with a tree
// trained at the first loss, the keyframes before it enter at that moment. Deterministic: the
// training is seeded, the database ordered, the queries break ties by keyframe id.
#pragma once

#include <memory>
#include <string>

#include "pipeline/frontend/relocalization_hook.h"
#include "pipeline/loop/keyframe_database.h"
#include "pipeline/loop/relocalization_options.h"
#include "pipeline/loop/vocabulary_tree.h"

namespace vismap::loop {

struct TrackerRelocalizerSummary {
  int attempts = 0;       // lost frames asked about
  int localized = 0;      // answered with a verified pose (the tracker may still reject it)
  int trainings = 0;      // trees trained ("train")
  int trained_on = 0;     // keyframes the current tree was trained on
  double training_s = 0;  // wall time of the trainings
  int database_keyframes = 0;
};

class TrackerRelocalizer final : public frontend::RelocalizationHook {
 public:
  // InputError naming the file when the vocabulary ("file") is missing or corrupt.
  explicit TrackerRelocalizer(TrackRelocalizationOptions options);

  void OnKeyframe(const frontend::Map& map, frontend::KeyframeId keyframe) override;
  frontend::RelocalizationAnswer Relocalize(const frontend::Map& map,
                                            const std::vector<Eigen::Vector2d>& left_pixels,
                                            const cv::Mat& left_descriptors) override;

  const TrackerRelocalizerSummary& summary() const { return summary_; }
  // The file's path, or "trained on the run's keyframes at the first loss".
  std::string vocabulary_source() const;

 private:
  // Trains a tree on the map's keyframes and rebuilds the database with them.
  void Train(const frontend::Map& map);
  void Insert(const frontend::Map& map, frontend::KeyframeId keyframe);

  TrackRelocalizationOptions options_;
  std::unique_ptr<VocabularyTree> tree_;
  std::unique_ptr<KeyframeDatabase> database_;
  TrackerRelocalizerSummary summary_;
};

}  // namespace vismap::loop
