// ReadBinaryArtifact (pipeline/core/artifact.h): the input is a whole container file (magic,
// version, size, payload, checksum); a payload that passes is read back with ByteReader's
// vector and string getters, as the artifact readers do.
// fuzz-libs: vismap_core
#include "pipeline/core/artifact.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fuzz = vismap::fuzz;
  const std::string path = fuzz::WriteScratchFile("artifact.bin", fuzz::AsString(data, size));
  fuzz::RunParser([&] {
    const std::string payload = vismap::ReadBinaryArtifact(path, "VMTEST01", 1);
    vismap::ByteReader r(payload, path);
    while (!r.AtEnd()) {
      switch (r.Get<uint8_t>() % 4) {
        case 0:
          r.GetVector<double>();
          break;
        case 1:
          r.GetVector<float>();
          break;
        case 2:
          r.GetString();
          break;
        default:
          r.Get<int64_t>();
          break;
      }
    }
  });
  return 0;
}
