// The variant's "loops" object (pipeline/variants/surf_ptam_loops.json): where the vocabulary
// comes from, how it is trained, the detector, and the ground-truth test of the `loops` stage.
//   "loops": {"enabled": true,
//             "vocabulary": {"source": "train" | "file", "file": "vocab.bin", "tree": {...}},
//             "detector": {...},                       // LoopDetectorOptions
//             "ground_truth": {"max_distance_m": 2.5, "max_angle_deg": 45}}
// "train": the tree is trained on the run's own keyframes (the offline case); "file": loaded
// from `file` (trained by `vismap vocab train`, e.g. on another dataset).
#pragma once

#include <string>

#include "pipeline/core/config.h"
#include "pipeline/loop/loop_detector.h"
#include "pipeline/loop/vocabulary_tree.h"

namespace vismap::loop {

struct LoopClosingOptions {
  bool enabled = false;
  std::string vocabulary_source = "train";  // "train" | "file"
  std::string vocabulary_file;
  VocabularyOptions tree;
  LoopDetectorOptions detector;
  // A candidate pair is a true revisit when the two keyframes' true left-camera centres lie
  // within max_distance_m and their viewing directions within max_angle_deg: views of the same
  // scene. 45 degrees is two thirds of the rigs' ~65 degree horizontal field of view (f = 500 px,
  // 640 px wide), so such views still share a large part of the image; 2.5 m is ~6 keyframe
  // spacings of the 0.4 m navigation keyframes.
  double true_max_distance_m = 2.5;
  double true_max_angle_deg = 45.0;

  bool Check(std::string* error) const;
  static LoopClosingOptions FromJson(JsonFields fields);
  Json ToJson() const;
};

}  // namespace vismap::loop
