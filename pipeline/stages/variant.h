// A variant file (DESIGN.md, "Variants and configuration"): every parameter of SPEC.md's
// table by name, in three objects, one per stage:
//   {"name": ..., "comment": ..., "features": {"surf": {...}, "corners": {...}, "patch_size": n},
//    "track": {...}, "fusion": {...}, "eval": {...}, "loops": {...}}
// ("features" is the features stage's FeatureOptions, "track" the TrackerOptions, "fusion"
// the odometry fusion's FusionOptions, used by the track stage (absent = vision only);
// "loops" the loops stage's LoopClosingOptions, pipeline/loop/loop_options.h (optional, off by
// default).)
// Defaults live in code; the effective values are written into each run's manifests.
#pragma once

#include <string>

#include "evaluation/eval_stage.h"
#include "pipeline/core/config.h"
#include "pipeline/features/frame_features.h"
#include "pipeline/frontend/tracker_options.h"
#include "pipeline/fusion/fusion_options.h"
#include "pipeline/loop/loop_options.h"

namespace vismap {

struct Variant {
  std::string name;
  std::string source;  // the file it came from
  features::FeatureOptions features;
  frontend::TrackerOptions track;
  fusion::FusionOptions fusion;
  EvalOptions eval;
  bool eval_given = false;  // the file has an "eval" object (else the dataset decides formats)
  loop::LoopClosingOptions loops;
  Json eval_json = Json::object();  // that object as given (which keys the variant sets)

  Json FeaturesJson() const { return features.ToJson(); }
  Json TrackJson() const { return track.ToJson(); }
};

// Reads and checks a variant file; InputError naming the file and key on any problem.
Variant LoadVariant(const std::string& path);

}  // namespace vismap
