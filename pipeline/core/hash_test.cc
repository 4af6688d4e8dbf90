#include "pipeline/core/hash.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "pipeline/core/errors.h"

namespace vismap {
namespace {

// Every single-bit change of a buffer that spans three 32-byte stripes and a tail gives a hash
// of its own: 800 flips, 800 distinct hashes, none the unchanged buffer's.
TEST(ContentHash64, EverySingleBitFlipChangesTheHash) {
  std::vector<unsigned char> bytes(100);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<unsigned char>(i * 37 + 11);
  const uint64_t original = ContentHash64(bytes.data(), bytes.size());
  std::set<uint64_t> seen{original};
  for (size_t i = 0; i < bytes.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      bytes[i] ^= static_cast<unsigned char>(1 << bit);
      seen.insert(ContentHash64(bytes.data(), bytes.size()));
      bytes[i] ^= static_cast<unsigned char>(1 << bit);
    }
  }
  EXPECT_EQ(seen.size(), 1u + 8 * bytes.size());
}

// Zeros of every length from 0 to 100 hash apart (the length is folded in), and the same bytes
// always hash alike.
TEST(ContentHash64, LengthCountsAndEqualBytesHashAlike) {
  const std::vector<unsigned char> zeros(100, 0);
  std::set<uint64_t> seen;
  for (size_t n = 0; n <= zeros.size(); ++n) seen.insert(ContentHash64(zeros.data(), n));
  EXPECT_EQ(seen.size(), zeros.size() + 1);
  const std::vector<unsigned char> copy = zeros;
  EXPECT_EQ(ContentHash64(copy.data(), 77), ContentHash64(zeros.data(), 77));
}

TEST(ContentHash64, FileHexIsTheHashOfItsBytesAndAMissingFileIsAnInputError) {
  const std::string path = ::testing::TempDir() + "/content_hash_test.bin";
  std::string bytes;
  for (int i = 0; i < 70000; ++i) bytes.push_back(static_cast<char>((i * 131) >> 3));
  std::ofstream(path, std::ios::binary) << bytes;
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx",
                static_cast<unsigned long long>(ContentHash64(bytes.data(), bytes.size())));
  EXPECT_EQ(ContentHashFileHex(path), hex);
  try {
    ContentHashFileHex(path + ".missing");
    FAIL() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("content_hash_test.bin.missing"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vismap
