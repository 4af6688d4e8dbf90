// A run's status in its study: OUT/status/<id>.json, written by `vismap study run` around the
// child `vismap run` ({"status": "Running" | "Done" | "Failed", "error": LINE | null}). Kept
// beside the run folder, not in it, so that run folders made serially, with --jobs or by GNU
// parallel compare equal, and one file per run so that concurrent processes never share one.
#pragma once

#include <string>

#include "pipeline/study/study_file.h"

namespace vismap::study {

struct RunStatus {
  std::string status;  // "done", "failed" or "missing" (never run, or interrupted while running)
  std::string error;   // the failed run's error line
};

RunStatus ReadRunStatus(const StudyRun& run);
// Writes the status file atomically; `status` "Running", "Done" or "Failed".
void WriteRunStatus(const StudyRun& run, const std::string& status, const std::string& error);

}  // namespace vismap::study
