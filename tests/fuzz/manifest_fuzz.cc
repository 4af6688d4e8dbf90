// ReadManifest and ManifestMatches (pipeline/core/artifact.h): the input is a stage
// folder's manifest.json.
// fuzz-libs: vismap_core
#include "pipeline/core/artifact.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fuzz = vismap::fuzz;
  const std::string path = fuzz::WriteScratchFile("stage/manifest.json", fuzz::AsString(data, size));
  const std::string dir = path.substr(0, path.size() - std::string("/manifest.json").size());
  fuzz::RunParser([&] { vismap::ReadManifest(dir, "features", 1); });
  fuzz::RunParser([&] {
    vismap::Manifest wanted;
    wanted.stage = "features";
    vismap::ManifestMatches(dir, wanted);
  });
  return 0;
}
