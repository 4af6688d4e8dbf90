// Cache keys of the stages (docs/reliability.md, "Cache keys"): what a stage's output depends
// on, hashed by content, never by paths or timings.
//
//   const std::string images = DatasetFramesHash(*dataset, n);   // first n frames
//
// DatasetFramesHash covers, for each of the first `frames` frames of the selection, its index,
// timestamp and the bytes of both image files (so a dataset re-rendered into the same folder
// with other noise gets another key; a dataset moved elsewhere keeps its key). The files are
// read once per process: the result is memoized by the files' paths, sizes and modification
// times, so the features and track stages of one `vismap run` hash the images once.
#pragma once

#include <string>

#include "datasets/dataset.h"
#include "pipeline/core/artifact.h"

namespace vismap::stages {

std::string DatasetFramesHash(const StereoDataset& dataset, int frames);

// The content part of another stage's manifest (config hash and input hashes, not timings,
// counts or tool version): what a downstream stage puts in its key for that input.
std::string ManifestContentHash(const Manifest& manifest);

}  // namespace vismap::stages
