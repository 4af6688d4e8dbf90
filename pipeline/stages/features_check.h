// Does RUN/features/ hold what the track stage assumes? (issue 11: `track` on features made
// by `vismap features --config` with another fast_threshold ran silently and recorded the
// variant's value.)
//
//   const Manifest features = CheckFeaturesFor(run + "/features", track_inputs, *dataset, n);
//
// Returns the features manifest when it was made with the variant's feature options, from
// this descriptor, segment and these images, for at least the first `frames` frames;
// otherwise throws one InputError naming the manifest and what differs (the first differing
// option with both values), and how to fix it.
#pragma once

#include <string>

#include "datasets/dataset.h"
#include "pipeline/core/artifact.h"
#include "pipeline/stages/track_stage.h"

namespace vismap::stages {

Manifest CheckFeaturesFor(const std::string& features_dir, const TrackStageInputs& track,
                          const StereoDataset& dataset, int frames);

// The first key path where two JSON values differ ("corners.fast_threshold: 30 vs 20"), or ""
// when they are equal.
std::string FirstDifference(const Json& a, const Json& b, const std::string& prefix = "");

}  // namespace vismap::stages
