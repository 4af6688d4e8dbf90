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

// A fast 64-bit hash of large contents (the datasets' images, which every run hashes for its
// cache keys): four lanes of xxHash64's round over 32-byte stripes (lane += word * P2, rotate by
// 31, * P1; words little-endian on any host), folded with the length, the last < 32 bytes by
// FNV-1a, and xxHash64's final avalanche. Not XXH64 itself (no compatibility claimed): about
// 8 bytes a cycle where FNV-1a, one multiply a byte, does a fraction of one.
uint64_t ContentHash64(const void* data, size_t size);
// ContentHash64 of a file's bytes, as 16 hex digits; InputError when it cannot be read.
std::string ContentHashFileHex(const std::string& path);

}  // namespace vismap
