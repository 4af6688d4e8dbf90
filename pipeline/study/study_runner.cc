#include "pipeline/study/study_runner.h"

#include <sys/types.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>

#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/core/output_folder.h"
#include "pipeline/study/child_process.h"
#include "pipeline/study/shared_features.h"
#include "pipeline/study/study_status.h"

namespace vismap::study {

namespace fs = std::filesystem;

namespace {

// One child process to run: its arguments and log; `before` runs in the parent just before the
// start (locks, folders), `after` with the child's exit.
struct Task {
  std::string label;
  std::vector<std::string> argv;
  std::string log_path;
  std::function<bool()> before;  // false: nothing to start (already there)
  std::function<void(const ChildExit&)> after;
};

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Runs the tasks, at most `jobs` children at a time, in order of the list.
void RunTasks(std::vector<Task>& tasks, int jobs) {
  struct Running {
    Task* task;
    std::chrono::steady_clock::time_point t0;
  };
  std::map<pid_t, Running> running;
  size_t next = 0;
  while (next < tasks.size() || !running.empty()) {
    while (next < tasks.size() && static_cast<int>(running.size()) < jobs) {
      Task& t = tasks[next++];
      if (t.before && !t.before()) continue;
      fs::remove(t.log_path);  // the log of this attempt only
      running[StartChild(t.argv, t.log_path)] = {&t, std::chrono::steady_clock::now()};
    }
    if (running.empty()) continue;
    const ChildExit e = WaitChild();
    auto it = running.find(e.pid);
    if (it == running.end()) continue;  // not one of ours
    const Running r = it->second;
    running.erase(it);
    r.task->after(e);
    char line[64];
    std::snprintf(line, sizeof(line), " (%.1f s)", Seconds(r.t0));
    LogInfo(r.task->label + (e.what.empty() ? ": done" : ": FAILED, " + e.what + ", log " + r.task->log_path) + line);
  }
}

}  // namespace

std::vector<std::string> RunCommand(const std::string& exe, const StudyFile& study, const StudyRun& run, bool force) {
  std::vector<std::string> argv = {exe, "-q", "run", "--dataset", run.descriptor, "--variant", run.config_path,
                                   "--out", run.run_dir, "--threads", std::to_string(study.threads)};
  if (!run.dataset->segment.empty()) argv.insert(argv.end(), {"--segment", run.dataset->segment});
  if (run.dataset->max_frames > 0) argv.insert(argv.end(), {"--max-frames", std::to_string(run.dataset->max_frames)});
  if (force) argv.push_back("--force");
  return argv;
}

StudyRunSummary RunStudy(const StudyFile& study, const std::vector<StudyRun>& runs, const StudyRunOptions& options) {
  VISMAP_CHECK(options.jobs >= 1, "at least one job");
  const std::vector<const StudyRun*> selected = SelectRuns(runs, options.only);
  const std::string exe = SelfExecutable();

  // 1. The preset datasets the selected runs read, each rendered once (under a lock: parallel
  // `study run --only` processes of one study share the renderings).
  std::vector<Task> renders;
  std::map<std::string, std::string> render_error;  // data dir -> why it is not there
  std::map<std::string, std::shared_ptr<FileLock>> locks;
  for (const StudyRun* r : selected) {
    if (r->data_dir.empty() || render_error.count(r->data_dir)) continue;
    render_error[r->data_dir] = "";
    const std::string dir = r->data_dir, name = fs::path(dir).filename().string();
    Task t;
    t.label = "render " + name;
    t.log_path = study.out_dir + "/logs/data_" + name + ".log";
    t.argv = {exe, "-q", "synth", "--preset", r->dataset->preset, "--seed", std::to_string(*r->seed), "--out", dir};
    if (r->dataset->max_frames > 0) t.argv.insert(t.argv.end(), {"--max-frames", std::to_string(r->dataset->max_frames)});
    t.before = [&locks, dir] {
      locks[dir] = std::make_shared<FileLock>(dir + ".lock");
      if (fs::exists(dir + "/dataset.json")) {
        locks.erase(dir);
        return false;
      }
      return true;
    };
    t.after = [&locks, &render_error, dir, log = t.log_path](const ChildExit& e) {
      if (!e.what.empty()) render_error[dir] = "rendering " + dir + " failed (" + e.what + "): " + ErrorLineOfLog(log);
      locks.erase(dir);
    };
    renders.push_back(std::move(t));
  }
  RunTasks(renders, options.jobs);

  // 2. One features stage per group of runs that read the same frames with the same features
  // options (shared_features.h); a failed one only costs the runs their own features stage.
  std::vector<SharedFeatures> shared = GroupSharedFeatures(study, selected);
  std::map<const StudyRun*, std::string> shared_dir_of;
  std::vector<Task> feature_tasks;
  for (const SharedFeatures& g : shared) {
    if (!g.first->data_dir.empty() && !render_error[g.first->data_dir].empty()) continue;
    for (const StudyRun* r : g.runs) shared_dir_of[r] = g.dir;
    Task t;
    t.label = "features shared by " + std::to_string(g.runs.size()) + " runs (" + g.first->id + ", ...)";
    t.log_path = study.out_dir + "/logs/shared_features_" + g.key + ".log";
    t.argv = SharedFeaturesCommand(exe, study, g);
    t.before = [&locks, dir = g.dir, config = g.config_path, features = g.features] {
      locks[dir] = std::make_shared<FileLock>(dir + ".lock");
      fs::create_directories(fs::path(dir).parent_path());
      WriteJsonFile(config, Json{{"features", features}});
      return true;  // the child says "up to date" itself when it is
    };
    t.after = [&locks, dir = g.dir](const ChildExit&) { locks.erase(dir); };
    feature_tasks.push_back(std::move(t));
  }
  RunTasks(feature_tasks, options.jobs);

  // 3. The runs.
  StudyRunSummary summary;
  std::vector<Task> tasks;
  int index = 0;
  const int total = static_cast<int>(selected.size());
  for (const StudyRun* r : selected) {
    ++index;
    Task t;
    t.label = "[" + std::to_string(index) + "/" + std::to_string(total) + "] " + r->id;
    t.log_path = r->log_path;
    t.argv = RunCommand(exe, study, *r, options.force);
    t.before = [&study, &summary, &render_error, &shared_dir_of, r, label = t.label] {
      std::string error = r->data_dir.empty() ? "" : render_error[r->data_dir];
      if (error.empty()) {
        try {
          // The study makes the run folder a vismap run folder (refusing one of another kind)
          // and freezes the run's configuration in it before the child starts.
          ClaimOutputFolder({r->run_dir, "run", false, {r->config_path, r->descriptor}});
          fs::create_directories(fs::path(r->config_path).parent_path());
          WriteJsonFile(r->config_path, r->effective_variant);
          WriteJsonFile(r->run_dir + "/study_run.json", FrozenRunJson(study, *r));
          if (shared_dir_of.count(r) && LinkSharedFeatures(shared_dir_of.at(r), r->run_dir))
            LogInfo(label + ": features/ linked from " + shared_dir_of.at(r));
        } catch (const InputError& e) {
          error = e.what();
        }
      }
      if (!error.empty()) {
        WriteRunStatus(*r, "Failed", error);
        ++summary.failed;
        LogInfo(label + ": FAILED, " + error);
        return false;
      }
      WriteRunStatus(*r, "Running", "");
      return true;
    };
    t.after = [&summary, r](const ChildExit& e) {
      if (e.what.empty()) {
        WriteRunStatus(*r, "Done", "");
        ++summary.done;
      } else {
        const std::string line = ErrorLineOfLog(r->log_path);
        WriteRunStatus(*r, "Failed", line.empty() ? "vismap run: " + e.what : line);
        ++summary.failed;
      }
    };
    tasks.push_back(std::move(t));
  }
  RunTasks(tasks, options.jobs);
  return summary;
}

}  // namespace vismap::study
