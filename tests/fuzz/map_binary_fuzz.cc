// ReadMapBinary (pipeline/stages/track_outputs.h, "VMMAP001" v2, RUN/local_ba/map.bin): an
// input that starts with the magic is the whole file; any other input is the payload, wrapped
// in a valid container so that the map parser behind the checksum is reached.
// fuzz-libs: vismap_stages
#include "pipeline/stages/track_outputs.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fuzz = vismap::fuzz;
  const std::string input = fuzz::AsString(data, size);
  const std::string magic = "VMMAP001";
  const std::string bytes = input.compare(0, magic.size(), magic) == 0
                                ? input
                                : fuzz::WrapInContainer(magic, vismap::kMapBinaryVersion, input);
  const std::string path = fuzz::WriteScratchFile("map.bin", bytes);
  fuzz::RunParser([&] { vismap::ReadMapBinary(path); });
  return 0;
}
