// The variant's "loops" object (pipeline/variants/surf_ptam_loops.json): where the vocabulary
// comes from, how it is trained, the detector, and the ground-truth test of the `loops` stage.
//   "loops": {"enabled": true,
//             "vocabulary": {"source": "train" | "file", "file": "vocab.bin", "tree": {...}},
//             "detector": {...},                       // LoopDetectorOptions
//             "ground_truth": {"max_distance_m": 2.5, "max_angle_deg": 45},
//             "online": {...}}                         // OnlineLoopOptions, the track stage's
// "train": the tree is trained on the run's own keyframes (the offline case); "file": loaded
// from `file` (trained by `vismap vocab train`, e.g. on another dataset).
#pragma once

#include <string>

#include "pipeline/core/config.h"
#include "pipeline/frontend/loop_closing_hook.h"
#include "pipeline/loop/loop_detector.h"
#include "pipeline/loop/pose_graph.h"
#include "pipeline/loop/vocabulary_tree.h"

namespace vismap::loop {

// "online": loop closing inside the track stage (thesis §5.4.1 "each time a new keyframe is
// stored", §6.8 map reuse; pipeline/loop/tracker_loop_closer.h):
//   {"enabled": true, "first_training_keyframes": 30, "retrain_growth": 2.0,
//    "correction": "pose_graph" | "none", "pose_graph": {sigmas, max_iterations},
//    "map_reuse": {"max_angle_deg": 60, "revisit_query_distance_m": 2.0}}
// Vocabulary "train": the tree is trained on the keyframes so far once there are
// first_training_keyframes (no loop can be accepted earlier: they are all "recent") and again
// whenever the keyframes have grown retrain_growth times since. "pose_graph": at each accepted
// loop the keyframes' poses are optimized over the chain and every loop so far (pose_graph.h)
// and the points move with their source keyframes, so the new keyframe sits where the loop
// measured it and the old points project where they are seen. revisit_query_distance_m: on map
// reuse a tracked frame is queried every that many metres (loop_closing_hook.h, RevisitQuery).
struct OnlineLoopOptions {
  bool enabled = false;
  int first_training_keyframes = 30;
  double retrain_growth = 2.0;
  std::string correction = "pose_graph";  // "pose_graph" | "none"
  PoseGraphOptions pose_graph;
  frontend::MapReuseOptions map_reuse;

  bool Check(std::string* error) const;
  Json ToJson() const;
};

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
  OnlineLoopOptions online;

  bool Check(std::string* error) const;
  static LoopClosingOptions FromJson(JsonFields fields);
  Json ToJson() const;
};

}  // namespace vismap::loop
