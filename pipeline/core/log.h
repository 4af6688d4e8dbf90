// Logging and progress. The verbosity is set once by the CLI (--quiet / --verbose); the
// library writes to stderr through these functions only.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace vismap {

enum class Verbosity { kQuiet = 0, kNormal = 1, kVerbose = 2 };

void SetVerbosity(Verbosity v);
Verbosity GetVerbosity();
void LogInfo(const std::string& message);     // normal and verbose
void LogVerbose(const std::string& message);  // verbose only
void LogWarning(const std::string& message);  // always, "warning: ..."

// Progress of a long loop: "label  123/456  41.0/s  ETA 0:07" redrawn on one line when
// stderr is a terminal and the verbosity is not quiet; silent otherwise (CI, pipes).
class Progress {
 public:
  Progress(std::string label, int64_t total);
  ~Progress();
  void Tick(int64_t n = 1);
  void Done();

 private:
  void Draw(bool final_line);
  std::string label_;
  int64_t total_;
  int64_t done_ = 0;
  bool active_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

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
