// Progress of a long stage, for a person watching a terminal:
//
//   track  1234/5580 frames  41.1 frames/s  ETA 1:46
//
// The line is redrawn in place ('\r', then "clear to end of line") at most five times a second
// and once more, with the elapsed time, when the stage is done. It is drawn ONLY when the stream
// is a terminal (isatty) and the verbosity is not quiet: logs, pipes, ctest and CI get nothing,
// so no artifact, test output or log file changes because of it.
//
//   Progress progress("track", n);            // unit "frames", stream stderr
//   for (int i = 0; i < n; ++i) { ...; progress.Tick(); }
//   progress.Done();                          // also done by the destructor
//
// Not thread-safe: stages with worker threads tick under their own lock (features_stage.cc).
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace vismap {

// The text of one progress line (no '\r', no newline), a pure function of its arguments:
//   "LABEL  DONE/TOTAL UNIT  RATE UNIT/s  ETA M:SS"   while done < total
//   "LABEL  DONE/TOTAL UNIT  RATE UNIT/s  took M:SS"  once done >= total, or when `finished`
//                                                   (a stage that stopped early: an error)
// RATE = done / elapsed_s with one decimal; ETA = (total - done) / RATE rounded to the second,
// "--:--" before the first unit is done; durations of an hour or more are H:MM:SS.
std::string FormatProgressLine(const std::string& label, int64_t done, int64_t total, const std::string& unit,
                               double elapsed_s, bool finished = false);

// "M:SS", or "H:MM:SS" from an hour on; negative seconds count as 0.
std::string FormatDuration(double seconds);

class Progress {
 public:
  // `out` is where the line goes (stderr by default; tests pass another stream).
  Progress(std::string label, int64_t total, std::string unit = "frames", std::FILE* out = stderr);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Tick(int64_t n = 1);
  void Done();
  // Whether lines are drawn: `out` is a terminal and the verbosity is not quiet.
  bool active() const { return active_; }

 private:
  void Draw(bool final_line);
  std::string label_;
  std::string unit_;
  std::FILE* out_;
  int64_t total_;
  int64_t done_ = 0;
  bool active_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace vismap
