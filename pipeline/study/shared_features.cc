#include "pipeline/study/shared_features.h"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "pipeline/core/errors.h"
#include "pipeline/core/hash.h"
#include "pipeline/features/frame_features.h"

namespace vismap::study {

namespace fs = std::filesystem;

namespace {

// The features options a run's variant gives, normalized (defaults filled in) so that two
// variant files that spell the same options differently share.
Json RunFeaturesOptions(const StudyRun& run) {
  const Json& v = run.effective_variant;
  const Json section = v.contains("features") ? v["features"] : Json::object();
  return features::FeatureOptions::FromJson(section, run.config_path).ToJson();
}

// Which frames the features stage reads: not a cache key (the child's stage checks the content
// of what it reads), only the name of the shared folder.
std::string GroupKey(const StudyRun& run, const Json& options) {
  return HashHex(run.descriptor + "\n" + run.dataset->segment + "\n" + std::to_string(run.dataset->max_frames) +
                 "\n" + options.dump());
}

void LinkTree(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  for (const fs::directory_entry& e : fs::directory_iterator(from)) {
    const fs::path target = to / e.path().filename();
    if (e.is_directory()) {
      LinkTree(e.path(), target);
    } else if (e.is_regular_file()) {
      std::error_code ec;
      fs::create_hard_link(e.path(), target, ec);
      if (ec) fs::copy_file(e.path(), target);  // another file system: a copy
    }
  }
}

}  // namespace

std::vector<SharedFeatures> GroupSharedFeatures(const StudyFile& study, const std::vector<const StudyRun*>& runs) {
  std::vector<SharedFeatures> groups;
  for (const StudyRun* r : runs) {
    const Json options = RunFeaturesOptions(*r);
    const std::string key = GroupKey(*r, options);
    SharedFeatures* g = nullptr;
    for (SharedFeatures& candidate : groups)
      if (candidate.key == key) g = &candidate;
    if (!g) {
      groups.push_back({key, study.out_dir + "/shared_features/" + key, study.out_dir + "/shared_features/" + key + ".json",
                        options, r, {}});
      g = &groups.back();
    }
    g->runs.push_back(r);
  }
  std::vector<SharedFeatures> shared;
  for (SharedFeatures& g : groups)
    if (g.runs.size() >= 2) shared.push_back(std::move(g));
  return shared;
}

std::vector<std::string> SharedFeaturesCommand(const std::string& exe, const StudyFile& study,
                                               const SharedFeatures& group) {
  const StudyRun& r = *group.first;
  std::vector<std::string> argv = {exe,    "-q", "features", "--dataset", r.descriptor, "--config", group.config_path,
                                   "--out", group.dir, "--threads", std::to_string(study.threads)};
  if (!r.dataset->segment.empty()) argv.insert(argv.end(), {"--segment", r.dataset->segment});
  if (r.dataset->max_frames > 0) argv.insert(argv.end(), {"--max-frames", std::to_string(r.dataset->max_frames)});
  return argv;
}

bool LinkSharedFeatures(const std::string& shared_dir, const std::string& run_dir) {
  const fs::path from = fs::path(shared_dir) / "features", to = fs::path(run_dir) / "features";
  if (!fs::exists(from / "manifest.json") || fs::exists(to)) return false;
  // A temporary of our pid (output_folder.h): a killed study's is removed by the next command
  // that claims the run folder, never taken for a finished features/.
  const fs::path partial = fs::path(run_dir) / ("features.partial." + std::to_string(getpid()));
  fs::remove_all(partial);
  LinkTree(from, partial);
  fs::rename(partial, to);
  return true;
}

}  // namespace vismap::study
