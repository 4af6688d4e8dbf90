// Logging. The verbosity is set once by the CLI (--quiet / --verbose); the library writes to
// stderr through these functions only. The progress line of long stages is `Progress`
// (progress.h, included here for the stages that log and draw progress).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "pipeline/core/progress.h"

namespace vismap {

enum class Verbosity { kQuiet = 0, kNormal = 1, kVerbose = 2 };

void SetVerbosity(Verbosity v);
Verbosity GetVerbosity();
void LogInfo(const std::string& message);     // normal and verbose
void LogVerbose(const std::string& message);  // verbose only
void LogWarning(const std::string& message);  // always, "warning: ..."

// Wall-clock stopwatch, seconds.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  void Restart() { start_ = std::chrono::steady_clock::now(); }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace vismap
