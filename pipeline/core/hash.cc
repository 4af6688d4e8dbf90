#include "pipeline/core/hash.h"

#include <cstdio>
#include <fstream>
#include <vector>

#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"

namespace vismap {

namespace {
constexpr uint64_t kFnvPrime = 1099511628211ULL;  // FNV-1a's 64-bit prime
}  // namespace

void Fnv1a64::Update(const void* data, size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    state_ ^= bytes[i];
    state_ *= kFnvPrime;
  }
}

namespace {

std::string Hex64(uint64_t value) {
  char buffer[17];
  std::snprintf(buffer, sizeof(buffer), "%016llx", static_cast<unsigned long long>(value));
  return buffer;
}

}  // namespace

std::string Fnv1a64::HexDigest() const { return Hex64(state_); }

std::string HashHex(const std::string& bytes) {
  Fnv1a64 h;
  h.Update(bytes);
  return h.HexDigest();
}

std::string HashFileHex(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, 0, "cannot open file");
  Fnv1a64 h;
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    h.Update(buffer.data(), static_cast<size_t>(in.gcount()));
  }
  return h.HexDigest();
}

namespace {

constexpr uint64_t kPrime1 = 0x9E3779B185EBCA87ULL;  // xxHash64's primes
constexpr uint64_t kPrime2 = 0xC2B2AE3D27D4EB4FULL;
constexpr uint64_t kPrime3 = 0x165667B19E3779F9ULL;

uint64_t RotateLeft(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }

uint64_t LittleEndianWord(const unsigned char* p) {
  uint64_t v = 0;
  for (int b = 7; b >= 0; --b) v = (v << 8) | p[b];  // one load on a little-endian host
  return v;
}

uint64_t Round(uint64_t lane, uint64_t word) { return RotateLeft(lane + word * kPrime2, 31) * kPrime1; }

}  // namespace

uint64_t ContentHash64(const void* data, size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  uint64_t lanes[4] = {kPrime1 + kPrime2, kPrime2, 0, 0 - kPrime1};
  size_t at = 0;
  for (; at + 32 <= size; at += 32) {
    for (int l = 0; l < 4; ++l) lanes[l] = Round(lanes[l], LittleEndianWord(bytes + at + 8 * l));
  }
  uint64_t h =
      RotateLeft(lanes[0], 1) + RotateLeft(lanes[1], 7) + RotateLeft(lanes[2], 12) + RotateLeft(lanes[3], 18);
  h ^= static_cast<uint64_t>(size) * kPrime3;
  for (; at < size; ++at) {  // the tail by FNV-1a's step
    h ^= bytes[at];
    h *= kFnvPrime;
  }
  h ^= h >> 33;
  h *= kPrime2;
  h ^= h >> 29;
  h *= kPrime3;
  h ^= h >> 32;
  return h;
}

std::string ContentHashFileHex(const std::string& path) {
  const std::string bytes = ReadFileBytes(path);  // an image file is a few hundred KB
  return Hex64(ContentHash64(bytes.data(), bytes.size()));
}

}  // namespace vismap
