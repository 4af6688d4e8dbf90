#include "pipeline/study/study_report.h"

#include <cstdio>
#include <filesystem>

#include "pipeline/core/artifact.h"
#include "pipeline/study/study_status.h"

namespace vismap::study {

namespace fs = std::filesystem;

namespace {

// JSON file's content, or null when the file is not there (a run that did not get so far).
Json ReadIfThere(const std::string& path) { return fs::exists(path) ? ReadJsonFile(path) : Json(); }

std::string Number(const Json& j) {
  if (!j.is_number()) return "";
  if (j.is_number_integer()) return std::to_string(j.get<int64_t>());
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", j.get<double>());
  return text;
}

Json At(const Json& j, const char* a, const char* b) {
  if (!j.is_object() || !j.contains(a) || !j[a].is_object() || !j[a].contains(b)) return Json();
  return j[a][b];
}

}  // namespace

Json RunsJson(const StudyFile& study, const std::vector<StudyRun>& runs) {
  Json list = Json::array();
  for (const StudyRun& r : runs) {
    const RunStatus s = ReadRunStatus(r);
    list.push_back({{"id", r.id},
                    {"dataset", r.dataset->name},
                    {"preset", r.dataset->preset.empty() ? Json() : Json(r.dataset->preset)},
                    {"seed", r.seed ? Json(*r.seed) : Json()},
                    {"variant", r.variant_stem},
                    {"overrides", r.override_->options},
                    {"run_dir", r.run_dir},
                    {"status", s.status},
                    {"error", s.error.empty() ? Json() : Json(s.error)}});
  }
  return {{"study", study.name}, {"study_file", study.path}, {"runs", list}};
}

std::string MetricsCsv(const std::vector<StudyRun>& runs) {
  std::string csv =
      "id,dataset,seed,variant,override,status,ate_mean,ate_std,ate_rmse,length_gt,length_est,matched,frames,"
      "lost_frames,reinitializations,keyframes,map_points,loops_true,loops_false\n";
  for (const StudyRun& r : runs) {
    const RunStatus s = ReadRunStatus(r);
    Json metrics, track, ba, loops;
    if (s.status == "done") {  // the figures of a finished run only
      metrics = ReadIfThere(r.run_dir + "/eval/metrics.json");
      track = ReadIfThere(r.run_dir + "/local_ba/manifest.json");
      ba = ReadIfThere(r.run_dir + "/full_ba/manifest.json");
      loops = ReadIfThere(r.run_dir + "/loop_candidates/manifest.json");
    }
    const Json map_points = ba.is_null() ? At(track, "counts", "map_points") : At(ba, "counts", "map_points");
    const std::vector<std::string> cells = {
        r.id, r.dataset->name, r.seed ? std::to_string(*r.seed) : "", r.variant_stem, r.override_->id, s.status,
        Number(At(metrics, "ate", "mean")), Number(At(metrics, "ate", "std")), Number(At(metrics, "ate", "rmse")),
        Number(At(metrics, "length", "gt")), Number(At(metrics, "length", "est")),
        Number(metrics.is_object() && metrics.contains("matched") ? metrics["matched"] : Json()),
        Number(At(track, "counts", "frames")), Number(At(track, "counts", "lost_frames")),
        Number(At(track, "counts", "reinitializations")), Number(At(track, "counts", "keyframes")),
        Number(map_points), Number(At(loops, "counts", "true_accepted")),
        Number(At(loops, "counts", "false_accepted"))};
    for (size_t i = 0; i < cells.size(); ++i) csv += (i ? "," : "") + cells[i];
    csv += "\n";
  }
  return csv;
}

void WriteStudyReportInputs(const StudyFile& study, const std::vector<StudyRun>& runs, const std::string& dir) {
  fs::create_directories(dir);
  WriteJsonFile(dir + "/runs.json", RunsJson(study, runs));
  AtomicWriteFile(dir + "/metrics.csv", MetricsCsv(runs));
}

}  // namespace vismap::study
