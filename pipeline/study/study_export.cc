#include "pipeline/study/study_export.h"

#include "pipeline/study/child_process.h"

namespace vismap::study {

namespace {

// `vismap -q study run STUDY [--runs DIR] --only` without the id.
std::string StudyRunPrefix(const std::string& exe, const StudyFile& study, const std::string& runs_override) {
  std::string line = ShellQuote(exe) + " -q study run " + ShellQuote(study.path);
  if (!runs_override.empty()) line += " --runs " + ShellQuote(study.out_dir);
  return line + " --only";
}

}  // namespace

std::string ParallelJobList(const std::string& exe, const StudyFile& study, const std::vector<const StudyRun*>& runs,
                            const std::string& runs_override) {
  const std::string prefix = StudyRunPrefix(exe, study, runs_override);
  std::string text;
  for (const StudyRun* r : runs) text += prefix + " " + ShellQuote(r->id) + "\n";
  return text;
}

std::string SlurmArrayScript(const std::string& exe, const StudyFile& study, const std::vector<const StudyRun*>& runs,
                             const std::string& runs_override) {
  const std::string logs = study.out_dir + "/logs";
  std::string s;
  s += "#!/bin/bash\n";
  s += "# The runs of study " + study.name + " (" + study.path + ") as a Slurm array, one run per task.\n";
  s += "# Submit: sbatch THIS_FILE. Re-submitting redoes only what is not finished (each task is a\n";
  s += "# resumable `vismap study run --only`). The study's folder must be on a file system the nodes share.\n";
  s += "#SBATCH --job-name=vismap-" + study.name + "\n";
  s += "#SBATCH --array=0-" + std::to_string(runs.empty() ? 0 : runs.size() - 1) + "\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(study.threads) + "\n";
  s += "#SBATCH --output=" + logs + "/slurm-%A_%a.out\n";
  s += "set -euo pipefail\n";
  s += "RUNS=(\n";
  for (const StudyRun* r : runs) s += "  " + ShellQuote(r->id) + "\n";
  s += ")\n";
  s += ": \"${SLURM_ARRAY_TASK_ID:?not a Slurm array task: submit this script with sbatch}\"\n";
  s += "if [ \"$SLURM_ARRAY_TASK_ID\" -ge \"${#RUNS[@]}\" ]; then\n";
  s += "  echo \"vismap: error: task $SLURM_ARRAY_TASK_ID: the study has ${#RUNS[@]} runs\" >&2\n";
  s += "  exit 2\n";
  s += "fi\n";
  s += "exec " + StudyRunPrefix(exe, study, runs_override) + " \"${RUNS[$SLURM_ARRAY_TASK_ID]}\"\n";
  return s;
}

}  // namespace vismap::study
