// `vismap study run`: renders the missing preset datasets, then runs every selected run as a
// child `vismap run` (resumable: the child skips the stages whose manifests match), at most
// `jobs` at a time. A failed run is marked Failed (status file, its error line) and the others
// go on. Each child gets the study's fixed --threads, so the bytes of a run folder do not depend
// on --jobs (docs/studies.md).
#pragma once

#include <string>
#include <vector>

#include "pipeline/study/study_file.h"

namespace vismap::study {

struct StudyRunOptions {
  int jobs = 1;
  std::vector<std::string> only;  // run ids (all when empty)
  bool force = false;             // `vismap run --force`: recompute every stage
};

struct StudyRunSummary {
  int done = 0;
  int failed = 0;
};

StudyRunSummary RunStudy(const StudyFile& study, const std::vector<StudyRun>& runs, const StudyRunOptions& options);

// The `vismap run` argument list of a run (argv[0] = `exe`).
std::vector<std::string> RunCommand(const std::string& exe, const StudyFile& study, const StudyRun& run, bool force);

}  // namespace vismap::study
