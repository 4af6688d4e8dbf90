// `vismap vocab train`: a vocabulary tree from a dataset's frames, described as the keyframes
// of a variant are (corners by features.corners, SURF descriptors at them at scale
// features.corner_surf_scale x 2^level, pipeline/features/frame_features.h), so that a tree
// trained on one dataset can serve the loops stage of another. One training document per used
// frame (every `stride`-th left image of the selection), in frame order.
#pragma once

#include <string>

#include "pipeline/loop/vocabulary_tree.h"
#include "pipeline/stages/variant.h"

namespace vismap {

struct VocabularyTrainingInputs {
  std::string dataset_descriptor;
  std::string segment;
  Variant variant;     // features.corners, features.corner_surf_scale (2.0 when 0) and loops.vocabulary.tree
  int stride = 10;     // every stride-th frame
  int max_frames = 0;  // > 0: only the first N frames of the selection
};

struct VocabularyTrainingSummary {
  int images = 0;
  int64_t descriptors = 0;
  double seconds = 0.0;
};

// InputError on a dataset without usable frames or descriptors.
loop::VocabularyTree TrainVocabularyOnDataset(const VocabularyTrainingInputs& inputs,
                                              VocabularyTrainingSummary* summary);

}  // namespace vismap
