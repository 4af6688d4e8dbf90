// A features/frames/NNNNNN.bin file (pipeline/features/frame_features.h, "VMFEATv1" v3) read
// the way the track stage reads it (stages::ReadFeaturesFrame: ReadBinaryArtifact, then
// ParseFrameFeatures): an input that starts with the magic is the whole file; any other
// input is the payload, wrapped in a valid container so that the parser behind the checksum
// is reached.
// fuzz-libs: vismap_features
#include <string>

#include "pipeline/core/artifact.h"
#include "pipeline/features/frame_features.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fuzz = vismap::fuzz;
  namespace features = vismap::features;
  const std::string magic = features::kFrameFeaturesMagic;
  const uint32_t version = features::kFrameFeaturesVersion;
  const std::string bytes = fuzz::WholeFileOrWrapped(fuzz::AsString(data, size), magic, version);
  const std::string path = fuzz::WriteScratchFile("000000.bin", bytes);
  fuzz::RunParser(
      [&] { features::ParseFrameFeatures(vismap::ReadBinaryArtifact(path, magic, version), path); });
  return 0;
}
