#include "pipeline/core/hash.h"

#include <cstdio>
#include <fstream>
#include <vector>

#include "pipeline/core/errors.h"

namespace vismap {

void Fnv1a64::Update(const void* data, size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    state_ ^= bytes[i];
    state_ *= 1099511628211ULL;
  }
}

std::string Fnv1a64::HexDigest() const {
  char buffer[17];
  std::snprintf(buffer, sizeof(buffer), "%016llx", static_cast<unsigned long long>(state_));
  return buffer;
}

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

}  // namespace vismap
