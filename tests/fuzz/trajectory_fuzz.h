// The body of the trajectory_<format> harnesses: ReadTrajectory of the input in one format
// (evaluation/trajectory_io.h); the kitti harness has its own (a times file too).
#pragma once

#include <string>

#include "evaluation/trajectory_io.h"
#include "tests/fuzz/fuzz_util.h"

namespace vismap::fuzz {

inline int FuzzTrajectory(const char* format, const uint8_t* data, size_t size) {
  const std::string path = WriteScratchFile(std::string("trajectory.") + format, AsString(data, size));
  TrajectoryReadOptions options;
  options.format = format;
  RunParser([&] { ReadTrajectory(path, options); });
  return 0;
}

}  // namespace vismap::fuzz
