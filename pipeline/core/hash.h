// FNV-1a 64-bit hashing: stable across runs and machines, for config hashes and checksums.
#pragma once

#include <cstdint>
#include <string>

namespace vismap {

class Fnv1a64 {
 public:
  void Update(const void* data, size_t size);
  void Update(const std::string& s) { Update(s.data(), s.size()); }
  uint64_t Digest() const { return state_; }
  std::string HexDigest() const;

 private:
  uint64_t state_ = 1469598103934665603ULL;
};

std::string HashHex(const std::string& bytes);
// Hash of a file's bytes; InputError when it cannot be read.
std::string HashFileHex(const std::string& path);

}  // namespace vismap
