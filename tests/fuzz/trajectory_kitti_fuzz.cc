// ReadTrajectory, format "kitti" (evaluation/trajectory_io.h): the input up to its first NUL
// is the poses file; what follows the NUL, if anything, is its times file (else the rate).
// fuzz-libs: vismap_evaluation
#include "evaluation/trajectory_io.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fuzz = vismap::fuzz;
  const auto [poses, times] = fuzz::SplitAtNul(fuzz::AsString(data, size));
  vismap::TrajectoryReadOptions options;
  options.format = "kitti";
  const std::string path = fuzz::WriteScratchFile("poses.txt", poses);
  if (size > poses.size()) options.times_path = fuzz::WriteScratchFile("times.txt", times);
  fuzz::RunParser([&] { vismap::ReadTrajectory(path, options); });
  return 0;
}
