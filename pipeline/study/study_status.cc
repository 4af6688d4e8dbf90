#include "pipeline/study/study_status.h"

#include <filesystem>

#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"

namespace vismap::study {

RunStatus ReadRunStatus(const StudyRun& run) {
  RunStatus s{"missing", ""};
  if (!std::filesystem::exists(run.status_path)) return s;
  const Json j = ReadJsonFile(run.status_path);
  const std::string status = j.value("status", "");
  if (status == "Done") s.status = "done";
  if (status == "Failed") {
    s.status = "failed";
    if (j.contains("error") && j["error"].is_string()) s.error = j["error"].get<std::string>();
  }
  return s;
}

void WriteRunStatus(const StudyRun& run, const std::string& status, const std::string& error) {
  VISMAP_CHECK(status == "Running" || status == "Done" || status == "Failed", "a run status, not " << status);
  std::filesystem::create_directories(std::filesystem::path(run.status_path).parent_path());
  Json j;
  j["id"] = run.id;
  j["status"] = status;
  j["error"] = error.empty() ? Json() : Json(error);
  WriteJsonFile(run.status_path, j);
}

}  // namespace vismap::study
