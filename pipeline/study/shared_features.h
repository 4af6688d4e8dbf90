// Runs of a study that read the same frames with the same features options share one features
// stage (a study's variants mostly differ after it: six of the seven thesis variants extract the
// same corners and SURF descriptors). The study computes it once into OUT/shared_features/<key>/
// and hard-links it into each run folder before the run's child starts; the child's features
// stage checks the manifest (options and image hashes) as for any run folder, so a shared stage
// that does not match is recomputed there, never trusted.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "pipeline/study/study_file.h"

namespace vismap::study {

struct SharedFeatures {
  std::string key;          // hash of descriptor, segment, max_frames and the features options
  std::string dir;          // OUT/shared_features/<key>: a run folder holding only features/
  std::string config_path;  // OUT/shared_features/<key>.json: {"features": ...} for `vismap features`
  Json features;            // the runs' features options (as the variant file gives them)
  const StudyRun* first = nullptr;  // the run whose dataset, segment and frames it reads
  std::vector<const StudyRun*> runs;
};

// The groups of two or more of `runs` with the same features input (single runs are left to
// compute their own); stable order (first run's order).
std::vector<SharedFeatures> GroupSharedFeatures(const StudyFile& study, const std::vector<const StudyRun*>& runs);

// `vismap features` for the group (argv of the child, `exe` the vismap binary).
std::vector<std::string> SharedFeaturesCommand(const std::string& exe, const StudyFile& study,
                                               const SharedFeatures& group);

// Hard-links the finished SHARED/features into RUN_DIR/features when the run has none yet
// (copies where a hard link cannot be made, e.g. across file systems); through a temporary
// folder renamed at the end, so a kill leaves no half-linked features/. Returns whether it linked.
bool LinkSharedFeatures(const std::string& shared_dir, const std::string& run_dir);

}  // namespace vismap::study
