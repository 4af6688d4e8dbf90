// `vismap study export`: the study's runs as jobs of an existing scheduler (no home-made one).
//  - GNU parallel: one line per run, `vismap -q study run STUDY --only ID` (absolute paths), for
//    `parallel -j N < FILE` on this machine or `parallel --sshloginfile HOSTS < FILE` with the
//    study's folder on a file system every host mounts at the same path.
//  - Slurm: an sbatch array script, task i = run i of `vismap study plan`; each task logs to
//    OUT/logs/slurm-<job>_<task>.out. Re-submitting it redoes nothing that is finished (each task
//    is a resumable `study run --only`).
// Each job renders the preset it needs under a lock (OUT/data/<name>.lock), so jobs that share
// a dataset render it once.
#pragma once

#include <string>
#include <vector>

#include "pipeline/study/study_file.h"

namespace vismap::study {

// `runs_override` is the --runs folder given on the command line ("" when none): passed on.
std::string ParallelJobList(const std::string& exe, const StudyFile& study, const std::vector<const StudyRun*>& runs,
                            const std::string& runs_override);
std::string SlurmArrayScript(const std::string& exe, const StudyFile& study, const std::vector<const StudyRun*>& runs,
                             const std::string& runs_override);

}  // namespace vismap::study
