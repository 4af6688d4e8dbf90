// `vismap localize`: one image localized against a finished run's map (the "wake-up" of thesis
// §4.3): RUN/local_ba/map.bin, the vocabulary of RUN/loop_candidates/vocabulary.bin (or a given
// file, or else one trained on the map's keyframes), the image described as the variant's
// keyframes are (corners + SURF at corner_surf_scale), then loop::Relocalize.
#pragma once

#include <string>

#include "pipeline/loop/relocalizer.h"
#include "pipeline/stages/variant.h"

namespace vismap {

struct LocalizeImageInputs {
  std::string run_dir;
  std::string left_image;
  std::string vocabulary_file;  // "" = RUN/loop_candidates/vocabulary.bin when present, else trained
  Variant variant;
  loop::RelocalizerOptions options;
};

struct LocalizeImageResult {
  loop::Relocalization relocalization;
  int keyframe_frame_index = -1;  // the dataset frame of the matched keyframe
  std::string vocabulary_source;
};

// InputError naming the file for an unreadable image, a missing map or a corrupt vocabulary.
LocalizeImageResult LocalizeImage(const LocalizeImageInputs& inputs);

}  // namespace vismap
