// Where tests find real data (DESIGN.md, "Datasets"): $VISMAP_DATA, else
// <source>/../shared/datasets. A test that needs a file calls VISMAP_REAL_DATA(var, "rel/path"):
// when it is missing the test is skipped with a message, or fails when VISMAP_REQUIRE_DATA=1
// (as .ci/run sets), so CI never skips the real-data checks silently.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace vismap::testing {

inline std::string RealDataRoot() {
  if (const char* env = std::getenv("VISMAP_DATA"); env && *env) return env;
  return std::string(VISMAP_SOURCE_DIR) + "/../shared/datasets";
}

inline bool RealDataRequired() {
  const char* env = std::getenv("VISMAP_REQUIRE_DATA");
  return env && std::string(env) == "1";
}

// A fresh, empty scratch folder for one test.
inline std::string ScratchDir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / ("vismap_test_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace vismap::testing

#define VISMAP_REAL_DATA(var, relative)                                                     \
  const std::string var = ::vismap::testing::RealDataRoot() + "/" + (relative);             \
  do {                                                                                      \
    if (!std::filesystem::exists(var)) {                                                    \
      if (::vismap::testing::RealDataRequired()) {                                          \
        FAIL() << "real data missing (VISMAP_REQUIRE_DATA=1): " << var;                     \
      } else {                                                                              \
        GTEST_SKIP() << "real data missing: " << var << " (set VISMAP_DATA)";               \
      }                                                                                     \
    }                                                                                       \
  } while (false)
