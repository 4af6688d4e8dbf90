#include "pipeline/stages/run_dataset.h"

#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"

namespace vismap {

std::unique_ptr<StereoDataset> OpenRunDataset(const Manifest& local_ba, const std::string& stage) {
  const Json& extra = local_ba.extra;
  if (!extra.contains("dataset") || !extra["dataset"].contains("descriptor")) return nullptr;
  const std::string descriptor = extra["dataset"]["descriptor"].get<std::string>();
  const std::string segment = extra.contains("config") && extra["config"].contains("segment")
                                  ? extra["config"]["segment"].get<std::string>()
                                  : "";
  try {
    return OpenDataset(descriptor, segment);
  } catch (const InputError& e) {
    LogWarning(stage + ": no ground truth: " + e.what());
    return nullptr;
  }
}

}  // namespace vismap
