// vismap study plan | run | report | export: a study file's runs (pipeline/study/, docs/studies.md).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "pipeline/app/commands.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/study/child_process.h"
#include "pipeline/study/study_export.h"
#include "pipeline/study/study_file.h"
#include "pipeline/study/study_report.h"
#include "pipeline/study/study_runner.h"
#include "pipeline/study/study_status.h"

namespace vismap::app {
namespace {

namespace fs = std::filesystem;

struct StudyArgs {
  std::string study, runs, out, parallel, slurm;
  std::vector<std::string> only;
  int jobs = 1;
  bool force = false, ids = false;
};

void AddStudyArguments(CLI::App* sub, StudyArgs* a) {
  sub->add_option("STUDY", a->study, "Study file (JSON, docs/studies.md)")->required();
  sub->add_option("--runs", a->runs, "The study's folder instead of its \"out\" (runs/, data/, logs/ ...)");
}

void Plan(const StudyArgs& a) {
  const study::StudyFile s = study::LoadStudy(a.study, a.runs);
  const std::vector<study::StudyRun> runs = study::PlanRuns(s);
  if (a.ids) {
    for (const study::StudyRun& r : runs) std::printf("%s\n", r.id.c_str());
    return;
  }
  std::printf("study %s: %zu runs in %s/runs/\n", s.name.c_str(), runs.size(), s.out_dir.c_str());
  std::printf("%-8s %s\n", "status", "run");
  for (const study::StudyRun& r : runs) {
    const study::RunStatus st = study::ReadRunStatus(r);
    std::printf("%-8s %s%s\n", st.status.c_str(), r.id.c_str(), st.error.empty() ? "" : ("  " + st.error).c_str());
  }
}

void Run(const StudyArgs& a) {
  const study::StudyFile s = study::LoadStudy(a.study, a.runs);
  const std::vector<study::StudyRun> runs = study::PlanRuns(s);
  study::StudyRunOptions options;
  options.jobs = a.jobs;
  options.only = a.only;
  options.force = a.force;
  const study::StudyRunSummary r = study::RunStudy(s, runs, options);
  if (GetVerbosity() != Verbosity::kQuiet || r.failed > 0)
    std::printf("study %s: %d done, %d failed (status: %s/status/)\n", s.name.c_str(), r.done, r.failed,
                s.out_dir.c_str());
  if (r.failed > 0) CommandExitCode() = 1;
}

void Report(const StudyArgs& a) {
  const study::StudyFile s = study::LoadStudy(a.study, a.runs);
  const std::vector<study::StudyRun> runs = study::PlanRuns(s);
  study::WriteStudyReportInputs(s, runs, a.out);
  LogInfo("wrote " + a.out + "/runs.json, " + a.out + "/metrics.csv");
  const std::string script = std::string(VISMAP_SOURCE_DIR) + "/scripts/report.py";
  if (!fs::exists(script)) {
    LogInfo("(no " + script + ": the tables, figures and report.html are not written)");
    return;
  }
  const study::ChildExit e =
      study::RunAttached({"/usr/bin/python3", script, a.out + "/runs.json", "--out", a.out});
  if (!e.what.empty()) {
    std::fprintf(stderr, "vismap: error: %s: %s\n", script.c_str(), e.what.c_str());
    CommandExitCode() = 1;
  }
}

void Export(const StudyArgs& a) {
  if (a.parallel.empty() == a.slurm.empty()) ThrowInputError("command line", 0, "give one of --parallel FILE, --slurm FILE");
  const study::StudyFile s = study::LoadStudy(a.study, a.runs);
  const std::vector<study::StudyRun> runs = study::PlanRuns(s);
  const std::vector<const study::StudyRun*> selected = study::SelectRuns(runs, a.only);
  const std::string exe = study::SelfExecutable();
  if (!a.parallel.empty()) {
    AtomicWriteFile(a.parallel, study::ParallelJobList(exe, s, selected, a.runs));
    LogInfo("wrote " + a.parallel + ": " + std::to_string(selected.size()) + " jobs (parallel -j N < " + a.parallel +
            ")");
  } else {
    AtomicWriteFile(a.slurm, study::SlurmArrayScript(exe, s, selected, a.runs));
    fs::create_directories(s.out_dir + "/logs");  // sbatch does not create the --output folder
    fs::permissions(a.slurm, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add);
    LogInfo("wrote " + a.slurm + ": an array of " + std::to_string(selected.size()) + " tasks (sbatch " + a.slurm +
            ")");
  }
}

void Register(CLI::App& app) {
  CLI::App* study = app.add_subcommand("study", "Studies: datasets x variants x seeds x overrides as runs");
  study->footer(
      "Writes: see vismap study run --help (the study's folder), vismap study report --help (DIR) and\n"
      "vismap study export --help (the job list). plan writes nothing.");
  study->require_subcommand(1);

  auto plan_args = std::make_shared<StudyArgs>();
  CLI::App* plan = study->add_subcommand("plan", "List a study's runs and their status");
  plan->footer("Writes: nothing. Prints one line per run: status (done, failed, missing) and run id.");
  AddStudyArguments(plan, plan_args.get());
  plan->add_flag("--ids", plan_args->ids, "Print only the run ids, one a line");
  plan->callback([plan_args] { Plan(*plan_args); });

  auto run_args = std::make_shared<StudyArgs>();
  CLI::App* run = study->add_subcommand("run", "Run a study's missing or stale runs (resumable)");
  run->footer(
      "Writes: in the study's folder OUT (its \"out\", or --runs):\n"
      "  data/<preset>_s<seed>[_<N>f]/   the rendered presets (vismap synth), when missing\n"
      "  configs/<id>.json               the run's effective variant (the variant file + the override)\n"
      "  runs/<id>/                      the vismap run folder (see vismap run --help) and study_run.json,\n"
      "                                  the frozen record of the run's configuration\n"
      "  logs/<id>.log                   the run's output; status/<id>.json: Done or Failed + error line\n"
      "Exit 1 when a run failed (the others still run).");
  AddStudyArguments(run, run_args.get());
  run->add_option("--jobs", run_args->jobs, "Runs at a time (default 1; the bytes do not depend on it)")
      ->check(CLI::Range(1, 256));
  run->add_option("--only", run_args->only, "Only these run ids (vismap study plan lists them)");
  run->add_flag("--force", run_args->force, "Recompute every stage of the selected runs");
  run->callback([run_args] { Run(*run_args); });

  auto report_args = std::make_shared<StudyArgs>();
  CLI::App* report = study->add_subcommand("report", "Gather a study's runs: tables, figures, report.html");
  report->footer(
      "Writes: in --out DIR:\n"
      "  runs.json      every run: id, dataset, preset, seed, variant, overrides, run_dir, status, error\n"
      "  metrics.csv    one row of figures per run (ATE, lengths, lost frames, map points, loops)\n"
      "  and what scripts/report.py writes from runs.json (tables, figures, report.html).");
  AddStudyArguments(report, report_args.get());
  report->add_option("--out", report_args->out, "Report folder")->required();
  report->callback([report_args] { Report(*report_args); });

  auto export_args = std::make_shared<StudyArgs>();
  CLI::App* exp = study->add_subcommand("export", "A study's runs as a GNU parallel job list or a Slurm array");
  exp->footer(
      "Writes: --parallel FILE: one `vismap study run STUDY --only ID` line per run (parallel -j N < FILE,\n"
      "or --sshloginfile with the study's folder on a shared file system); --slurm FILE: an sbatch array\n"
      "script, one run per task (logs in OUT/logs/slurm-<job>_<task>.out, the folder created now; re-submit:\n"
      "finished runs skip).");
  AddStudyArguments(exp, export_args.get());
  exp->add_option("--parallel", export_args->parallel, "GNU parallel job list to write");
  exp->add_option("--slurm", export_args->slurm, "sbatch array script to write");
  exp->add_option("--only", export_args->only, "Only these run ids");
  exp->callback([export_args] { Export(*export_args); });
}

CommandRegistrar registrar("study", Register);

}  // namespace
}  // namespace vismap::app
