// ReadKeyframesBinary (pipeline/stages/track_outputs.h, "VMKEYFR1" v2,
// RUN/keyframes/keyframes.bin): an input that starts with the magic is the whole file; any other
// input is the payload, wrapped in a valid container so that the parser behind the checksum is
// reached.
// fuzz-libs: vismap_stages
#include "pipeline/stages/track_outputs.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fuzz = vismap::fuzz;
  const std::string bytes =
      fuzz::WholeFileOrWrapped(fuzz::AsString(data, size), "VMKEYFR1", vismap::kKeyframesBinaryVersion);
  const std::string path = fuzz::WriteScratchFile("keyframes.bin", bytes);
  fuzz::RunParser([&] { vismap::ReadKeyframesBinary(path); });
  return 0;
}
