// ReadLoopsFile (pipeline/loop/loop_types.h): the input is RUN/loop_candidates/loops.json.
// fuzz-libs: vismap_loop
#include "pipeline/loop/loop_types.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vismap::fuzz::WriteScratchFile("loops.json", vismap::fuzz::AsString(data, size));
  vismap::fuzz::RunParser([&] { vismap::loop::ReadLoopsFile(path); });
  return 0;
}
