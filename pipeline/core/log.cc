#include "pipeline/core/log.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>

namespace vismap {

static std::atomic<int> g_verbosity{static_cast<int>(Verbosity::kNormal)};

void SetVerbosity(Verbosity v) { g_verbosity = static_cast<int>(v); }
Verbosity GetVerbosity() { return static_cast<Verbosity>(g_verbosity.load()); }

void LogInfo(const std::string& message) {
  if (GetVerbosity() >= Verbosity::kNormal) std::fprintf(stderr, "%s\n", message.c_str());
}
void LogVerbose(const std::string& message) {
  if (GetVerbosity() >= Verbosity::kVerbose) std::fprintf(stderr, "%s\n", message.c_str());
}
void LogWarning(const std::string& message) { std::fprintf(stderr, "warning: %s\n", message.c_str()); }

Progress::Progress(std::string label, int64_t total)
    : label_(std::move(label)), total_(total),
      active_(GetVerbosity() != Verbosity::kQuiet && ::isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

Progress::~Progress() { Done(); }

void Progress::Tick(int64_t n) {
  done_ += n;
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ > std::chrono::milliseconds(200) || done_ == total_) {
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
  const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
  const int eta = (rate > 0 && total_ > done_) ? static_cast<int>((total_ - done_) / rate) : 0;
  std::fprintf(stderr, "\r%s  %lld/%lld  %.1f/s  ETA %d:%02d\033[K%s", label_.c_str(),
               static_cast<long long>(done_), static_cast<long long>(total_), rate, eta / 60, eta % 60,
               final_line ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace vismap
