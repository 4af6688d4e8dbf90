// ReadMapBinary (pipeline/stages/track_outputs.h, "VMMAP001" v2, RUN/local_ba/map.bin): an
// input that starts with the magic is the whole file; any other input is the payload, wrapped
// in a valid container so that the map parser behind the checksum is reached.
// fuzz-libs: vismap_stages
#include "pipeline/stages/track_outputs.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fuzz = vismap::fuzz;
  const std::string bytes =
      fuzz::WholeFileOrWrapped(fuzz::AsString(data, size), "VMMAP001", vismap::kMapBinaryVersion);
  const std::string path = fuzz::WriteScratchFile("map.bin", bytes);
  fuzz::RunParser([&] { vismap::ReadMapBinary(path); });
  return 0;
}
