// A variant file (DESIGN.md, "Variants and configuration"): every parameter of SPEC.md's
// table by name, in three objects, one per stage:
//   {"name": ..., "comment": ..., "features": {"surf": {...}, "corners": {...}, "patch_size": n},
//    "track": {...}, "fusion": {...}, "relocalization": {...}, "eval": {...}, "loops": {...},
//    "full_ba": {...}}
// ("features" is the features stage's FeatureOptions, "track" the TrackerOptions, "fusion"
// the odometry fusion's FusionOptions, used by the track stage (absent = vision only);
// "relocalization" the track stage's TrackRelocalizationOptions,
// pipeline/loop/relocalization_options.h (optional, off by default: a lost track re-initializes);
// "loops" the loops stage's LoopClosingOptions, pipeline/loop/loop_options.h (optional, off by
// default); "full_ba" the ba stage's FullBaStageOptions, full_ba_stage.h (optional, the stage
// runs when given).)
// Defaults live in code; the effective values are written into each run's manifests.
#pragma once

#include <string>

#include "evaluation/eval_stage.h"
#include "pipeline/core/config.h"
#include "pipeline/features/frame_features.h"
#include "pipeline/frontend/tracker_options.h"
#include "pipeline/fusion/fusion_options.h"
#include "pipeline/loop/loop_options.h"
#include "pipeline/loop/relocalization_options.h"
#include "pipeline/stages/full_ba_stage.h"

namespace vismap {

struct Variant {
  std::string name;
  std::string source;  // the file it came from
  features::FeatureOptions features;
  frontend::TrackerOptions track;
  fusion::FusionOptions fusion;
  loop::TrackRelocalizationOptions relocalization;
  EvalOptions eval;
  bool eval_given = false;  // the file has an "eval" object (else the dataset decides formats)
  loop::LoopClosingOptions loops;
  Json eval_json = Json::object();  // that object as given (which keys the variant sets)
  FullBaStageOptions full_ba;       // the `ba` stage (full_ba_stage.h)
  bool full_ba_given = false;       // the file has a "full_ba" object: `vismap run` runs the stage

  Json FeaturesJson() const { return features.ToJson(); }
  Json TrackJson() const { return track.ToJson(); }
};

// Reads and checks a variant file; InputError naming the file and key on any problem.
Variant LoadVariant(const std::string& path);
// The same checks on a variant already parsed (`path` names it in messages): `vismap study`
// checks a variant merged with a study's overrides before it writes it.
Variant VariantFromJson(const Json& j, const std::string& path);

}  // namespace vismap
