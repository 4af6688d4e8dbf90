// `vismap study report`: gathers a study's runs, whichever way they were made (`study run`,
// --jobs, GNU parallel, Slurm), into DIR/runs.json (the contract with scripts/report.py) and
// DIR/metrics.csv (one row of figures per run, the input of the CI accuracy check).
//
// runs.json: {"study": NAME, "study_file": ABS_PATH, "runs": [{"id", "dataset" (name), "preset"
// (or null), "seed" (or null), "variant" (file stem), "overrides" (the options object), "run_dir"
// (absolute), "status" ("done" | "failed" | "missing"), "error" (or null)}]}.
//
// metrics.csv columns (empty where the run has no such figure): id, dataset, seed, variant,
// override, status, then from RUN/eval/metrics.json ate_mean, ate_std, ate_rmse, length_gt,
// length_est, matched; from RUN/local_ba/manifest.json frames, lost_frames, reinitializations,
// keyframes, map_points (RUN/full_ba/manifest.json's when the ba stage ran); from
// RUN/loop_candidates/manifest.json loops_true, loops_false (accepted loops that are true / false
// revisits by the ground truth).
#pragma once

#include <string>
#include <vector>

#include "pipeline/core/config.h"
#include "pipeline/study/study_file.h"

namespace vismap::study {

Json RunsJson(const StudyFile& study, const std::vector<StudyRun>& runs);
std::string MetricsCsv(const std::vector<StudyRun>& runs);

// Writes DIR/runs.json and DIR/metrics.csv.
void WriteStudyReportInputs(const StudyFile& study, const std::vector<StudyRun>& runs, const std::string& dir);

}  // namespace vismap::study
