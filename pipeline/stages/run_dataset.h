// The dataset a finished run was tracked on, as its local_ba/manifest.json records it
// (extra.dataset.descriptor and extra.config.segment): the stages that run offline on a run
// folder (`loops`, `ba`) open it for the ground truth and the extrinsics.
#pragma once

#include <memory>
#include <string>

#include "datasets/dataset.h"
#include "pipeline/core/artifact.h"

namespace vismap {

// Null when the manifest names no descriptor or it cannot be opened any more (moved, edited):
// a warning "STAGE: no ground truth: why" then, never an error — the stage still runs.
std::unique_ptr<StereoDataset> OpenRunDataset(const Manifest& local_ba, const std::string& stage);

}  // namespace vismap
