#include "pipeline/core/log.h"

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

}  // namespace vismap
