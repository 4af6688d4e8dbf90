// LoadVariant (pipeline/stages/variant.h): the input is a variant file
// (pipeline/variants/*.json: features, track and eval options).
// fuzz-libs: vismap_stages
#include "pipeline/stages/variant.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vismap::fuzz::WriteScratchFile("variant.json", vismap::fuzz::AsString(data, size));
  vismap::fuzz::RunParser([&] { vismap::LoadVariant(path); });
  return 0;
}
