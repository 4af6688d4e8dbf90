// A tmpfs of a given size mounted on a folder for a test's lifetime, for the disk-full paths.
// Mounting needs root: when mounted() is false the test skips (GTEST_SKIP) instead.
#pragma once

#include <sys/mount.h>

#include <string>
#include <utility>

namespace vismap::testing {

class ScopedTmpfs {
 public:
  ScopedTmpfs(std::string folder, const std::string& size) : folder_(std::move(folder)) {
    mounted_ = ::mount("tmpfs", folder_.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
  }
  ~ScopedTmpfs() {
    if (mounted_) ::umount(folder_.c_str());
  }
  ScopedTmpfs(const ScopedTmpfs&) = delete;
  ScopedTmpfs& operator=(const ScopedTmpfs&) = delete;
  bool mounted() const { return mounted_; }

 private:
  std::string folder_;
  bool mounted_ = false;
};

}  // namespace vismap::testing
