// The variant's "relocalization" object (read by the track stage, like "fusion"): whether a
// lost track asks the vocabulary tree for its pose before re-initializing, where the tree
// comes from, and how a candidate keyframe is verified.
//   "relocalization": {"enabled": true,
//                      "vocabulary": {"source": "train" | "file", "file": "vocab.bin",
//                                     "tree": {...},            // VocabularyOptions, for "train"
//                                     "retrain_growth": 1.5},
//                      "candidates": 5,                         // keyframes verified per lost frame
//                      "verification": {...}}                   // VerificationOptions
// "file": the tree is loaded from `file` (`vismap vocab train`, e.g. another dataset) when the
// stage starts and every keyframe is inserted into the database as it is made. "train" (the
// default; no file needed): at the first lost frame the tree is trained on the keyframes so
// far (seeded by tree.seed: deterministic), the database filled with them, and later keyframes
// inserted as they are made; at a later loss it is trained again when the map has grown by
// `retrain_growth` times since (the words then cover the places seen since).
#pragma once

#include <string>

#include "pipeline/core/config.h"
#include "pipeline/loop/relocalizer.h"
#include "pipeline/loop/vocabulary_tree.h"

namespace vismap::loop {

struct TrackRelocalizationOptions {
  bool enabled = false;
  std::string vocabulary_source = "train";  // "train" | "file"
  std::string vocabulary_file;
  VocabularyOptions tree;
  double retrain_growth = 1.5;  // "train": retrain when keyframes >= this x those trained on
  RelocalizerOptions relocalizer;

  bool Check(std::string* error) const;
  // InputError naming `source` and the key on a bad or unknown key.
  static TrackRelocalizationOptions FromJson(JsonFields fields);
  Json ToJson() const;
};

}  // namespace vismap::loop
