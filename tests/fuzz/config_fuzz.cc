// The JSON configuration layer (pipeline/core/config.h) as `vismap features --config FILE`
// uses it: ReadJsonFile, then FeatureOptions::FromJson of its "features" object (or of the
// whole file), then the options merged over the defaults (MergeJson) and read once more.
// fuzz-libs: vismap_features
#include "pipeline/core/config.h"
#include "pipeline/features/frame_features.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fuzz = vismap::fuzz;
  const std::string path = fuzz::WriteScratchFile("config.json", fuzz::AsString(data, size));
  fuzz::RunParser([&] {
    const vismap::Json json = vismap::ReadJsonFile(path);
    const vismap::Json section = json.contains("features") ? json["features"] : json;
    vismap::features::FeatureOptions::FromJson(section, path);
  });
  fuzz::RunParser([&] {
    const vismap::Json merged =
        vismap::MergeJson(vismap::features::FeatureOptions().ToJson(), vismap::ReadJsonFile(path));
    vismap::features::FeatureOptions::FromJson(merged, path);
  });
  return 0;
}
