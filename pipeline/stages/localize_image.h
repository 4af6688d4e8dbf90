// `vismap localize`: one image localized against a finished run's map (the "wake-up" of thesis
// §4.3): RUN/local_ba/map.bin, the vocabulary of RUN/loop_candidates/vocabulary.bin (or a given
// file, or else one trained on the map's keyframes), the image described as the variant's
// keyframes are (corners + SURF at corner_surf_scale), then loop::Relocalize. With a right image
// the pose is checked against the pair's own stereo depths (loop/stereo_check.h): a pose the
// right image disagrees with is not localized.
#pragma once

#include <string>

#include "pipeline/loop/relocalizer.h"
#include "pipeline/loop/stereo_check.h"
#include "pipeline/stages/variant.h"

namespace vismap {

struct LocalizeImageInputs {
  std::string run_dir;
  std::string left_image;
  std::string right_image;      // "" = the left image alone
  std::string vocabulary_file;  // "" = RUN/loop_candidates/vocabulary.bin when present, else trained
  Variant variant;
  loop::RelocalizerOptions options;
  loop::StereoCheckOptions stereo_check;
};

struct LocalizeImageResult {
  loop::Relocalization relocalization;
  int keyframe_frame_index = -1;  // the dataset frame of the matched keyframe
  std::string vocabulary_source;
  bool stereo_checked = false;  // a right image was given and the left one localized
  loop::StereoCheck stereo;
  bool localized() const { return relocalization.localized && (!stereo_checked || stereo.passed); }
};

// InputError naming the file for an unreadable image or one of another size than the map's
// camera, a missing map or a corrupt vocabulary.
LocalizeImageResult LocalizeImage(const LocalizeImageInputs& inputs);

}  // namespace vismap
