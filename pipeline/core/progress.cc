#include "pipeline/core/progress.h"

#include <unistd.h>

#include <cmath>

#include "pipeline/core/log.h"

namespace vismap {

std::string FormatDuration(double seconds) {
  const int64_t s = seconds > 0 ? static_cast<int64_t>(std::llround(seconds)) : 0;
  char text[48];
  if (s >= 3600) {
    std::snprintf(text, sizeof(text), "%lld:%02lld:%02lld", static_cast<long long>(s / 3600),
                  static_cast<long long>(s / 60 % 60), static_cast<long long>(s % 60));
  } else {
    std::snprintf(text, sizeof(text), "%lld:%02lld", static_cast<long long>(s / 60),
                  static_cast<long long>(s % 60));
  }
  return text;
}

std::string FormatProgressLine(const std::string& label, int64_t done, int64_t total, const std::string& unit,
                               double elapsed_s, bool finished) {
  const double rate = (elapsed_s > 0 && done > 0) ? done / elapsed_s : 0.0;
  std::string tail;
  if (finished || done >= total) {
    tail = "took " + FormatDuration(elapsed_s);
  } else if (rate > 0) {
    tail = "ETA " + FormatDuration((total - done) / rate);
  } else {
    tail = "ETA --:--";
  }
  char head[160];
  std::snprintf(head, sizeof(head), "  %lld/%lld %s  %.1f %s/s  ", static_cast<long long>(done),
                static_cast<long long>(total), unit.c_str(), rate, unit.c_str());
  return label + head + tail;
}

Progress::Progress(std::string label, int64_t total, std::string unit, std::FILE* out)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      out_(out),
      total_(total),
      active_(out != nullptr && GetVerbosity() != Verbosity::kQuiet && ::isatty(::fileno(out))),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { Done(); }

void Progress::Tick(int64_t n) {
  done_ += n;
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ > std::chrono::milliseconds(200)) {
    last_draw_ = now;
    Draw(false);
  }
}

void Progress::Done() {
  if (finished_) return;
  finished_ = true;
  if (active_) Draw(true);
}

void Progress::Draw(bool final_line) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(out_, "\r%s\033[K%s",
               FormatProgressLine(label_, done_, total_, unit_, elapsed, final_line).c_str(),
               final_line ? "\n" : "");
  std::fflush(out_);
}

}  // namespace vismap
