// ReadTrajectory, format "gps" (evaluation/trajectory_io.h): the input is the file.
// fuzz-libs: vismap_evaluation
#include "tests/fuzz/trajectory_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return vismap::fuzz::FuzzTrajectory("gps", data, size);
}
