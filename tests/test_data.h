// Where tests find real data (DESIGN.md, "Datasets"): $VISMAP_DATA, else
// <source>/../shared/datasets. A test that needs a file calls VISMAP_REAL_DATA(var, "rel/path"):
// when it is missing the test is skipped with a message, or fails when VISMAP_REQUIRE_DATA=1
// (as .ci/run sets), so CI never skips the real-data checks silently.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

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

// The scratch folders of this process, removed at its exit when every test passed (kept for a
// look when one failed): left behind, a day of suite runs filled the disk (22 GB in /tmp).
class ScratchRegistry {
 public:
  static ScratchRegistry& Get() {
    static ScratchRegistry registry;
    return registry;
  }
  void Add(const std::filesystem::path& dir) { dirs_.push_back(dir); }
  ~ScratchRegistry() {
    const ::testing::UnitTest* unit = ::testing::UnitTest::GetInstance();
    if (unit && unit->Failed()) return;
    for (const std::filesystem::path& dir : dirs_) {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  }

 private:
  ScratchRegistry() = default;
  std::vector<std::filesystem::path> dirs_;
};

// A fresh, empty scratch folder, private to the running test (ctest runs tests in parallel)
// and to this process; removed when the process ends with every test passed.
inline std::string ScratchDir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string test = info ? std::string(info->test_suite_name()) + "." + info->name() : "global";
  const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                  ("vismap_test_" + test + "_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  ScratchRegistry::Get().Add(p);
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
