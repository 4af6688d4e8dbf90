#include "pipeline/core/artifact.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "pipeline/core/errors.h"
#include "tests/scoped_tmpfs.h"

namespace fs = std::filesystem;

namespace vismap {
namespace {

std::string TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vismap_artifact_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

TEST(Artifact, BinaryRoundTripAndCorruptionDetected) {
  const std::string dir = TempDir("binary");
  ByteWriter w;
  w.Put<int32_t>(42);
  w.PutVector(std::vector<float>{1.f, 2.f, 3.f});
  w.PutString("hello");
  const std::string path = dir + "/x.bin";
  WriteBinaryArtifact(path, "VMTEST01", 3, w.bytes());
  const std::string payload = ReadBinaryArtifact(path, "VMTEST01", 3);
  ByteReader r(payload, path);
  EXPECT_EQ(r.Get<int32_t>(), 42);
  EXPECT_EQ(r.GetVector<float>(), (std::vector<float>{1.f, 2.f, 3.f}));
  EXPECT_EQ(r.GetString(), "hello");
  EXPECT_TRUE(r.AtEnd());
  EXPECT_THROW(ReadBinaryArtifact(path, "VMTEST01", 4), InputError);
  EXPECT_THROW(ReadBinaryArtifact(path, "VMOTHER1", 3), InputError);
  // Flip one payload byte: checksum must catch it.
  std::string bytes = ReadFileBytes(path);
  bytes[22] ^= 0x01;
  std::ofstream(path, std::ios::binary) << bytes;
  EXPECT_THROW(ReadBinaryArtifact(path, "VMTEST01", 3), InputError);
  // Truncate.
  std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() - 3);
  EXPECT_THROW(ReadBinaryArtifact(path, "VMTEST01", 3), InputError);
}

// FNV-1a 64 written out here, so that the container's bytes are checked against the format
// (artifact.h) and not against the code that writes them.
uint64_t ReferenceFnv1a64(const std::string& bytes) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

template <typename T>
std::string LittleEndian(T value) {
  std::string s(sizeof(T), '\0');
  std::memcpy(s.data(), &value, sizeof(T));
  return s;
}

TEST(Artifact, StreamedWriterFlushesAndWritesTheContainersBytes) {
  const std::string dir = TempDir("streamed");
  std::string payload;
  for (int i = 0; i < 1000; ++i) payload += LittleEndian<int32_t>(i * 7919);
  payload += LittleEndian<uint64_t>(3) + std::string("abc");
  const std::string expected = std::string("VMTEST02") + LittleEndian<uint32_t>(5) +
                               LittleEndian<uint64_t>(payload.size()) + payload +
                               LittleEndian<uint64_t>(ReferenceFnv1a64(payload));
  const std::string path = dir + "/streamed.bin";
  {
    // A 64-byte flush threshold: the payload reaches the file in ~60 pieces.
    BinaryArtifactWriter out(path, "VMTEST02", 5, 64);
    for (int i = 0; i < 1000; ++i) {
      out.payload().Put<int32_t>(i * 7919);
      if (i == 500) {
        EXPECT_LT(out.payload().bytes().size(), 64u + 4u);  // flushed, not accumulated
      }
    }
    out.payload().PutString("abc");
    EXPECT_FALSE(fs::exists(path));  // nothing in place before Commit()
    out.Commit();
  }
  EXPECT_EQ(ReadFileBytes(path), expected);
  EXPECT_EQ(ReadBinaryArtifact(path, "VMTEST02", 5), payload);
  // The one-shot writer writes the same bytes.
  WriteBinaryArtifact(dir + "/one_shot.bin", "VMTEST02", 5, payload);
  EXPECT_EQ(ReadFileBytes(dir + "/one_shot.bin"), expected);
  // Only the two artifacts: no temporary file left.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 2);
}

// A map.bin-sized stream: 4 MiB flushes and a large appended block give the container of the
// reference checksum over the whole payload, and a write that runs out of space mid-stream is
// one InputError naming the file that leaves nothing behind.
TEST(Artifact, LargeStreamsGiveTheContainerAndAFullDiskLeavesNothing) {
  const std::string dir = TempDir("large");
  std::string block(3 << 20, '\0');
  for (size_t i = 0; i < block.size(); ++i) block[i] = static_cast<char>((i * 2654435761u) >> 13);
  const std::string path = dir + "/large.bin";
  std::string payload;
  {
    BinaryArtifactWriter out(path, "VMTEST02", 7);  // 4 MiB flushes
    for (int i = 0; i < (5 << 20) / 8; ++i) out.payload().Put<uint64_t>(i * 0x9E3779B97F4A7C15ull);
    for (int i = 0; i < (5 << 20) / 8; ++i) payload += LittleEndian<uint64_t>(i * 0x9E3779B97F4A7C15ull);
    out.Append(block.data(), block.size());  // a 3 MiB chunk after a partial flush
    payload += block;
    out.payload().PutString("tail");
    payload += LittleEndian<uint64_t>(4) + std::string("tail");
    out.Commit();
  }
  const std::string expected = std::string("VMTEST02") + LittleEndian<uint32_t>(7) +
                               LittleEndian<uint64_t>(payload.size()) + payload +
                               LittleEndian<uint64_t>(ReferenceFnv1a64(payload));
  const std::string written = ReadFileBytes(path);
  ASSERT_EQ(written.size(), expected.size());
  EXPECT_TRUE(written == expected) << "the container's bytes differ (checksum: last 8 bytes)";

  const std::string small = dir + "/small";
  fs::create_directories(small);
  const testing::ScopedTmpfs tmpfs(small, "2m");
  if (!tmpfs.mounted())
    GTEST_SKIP() << "cannot mount a 2 MiB tmpfs here (needs root): the failing write is not tried";
  try {
    BinaryArtifactWriter out(small + "/x.bin", "VMTEST02", 7);
    out.Append(block.data(), block.size());  // 3 MiB into 2: ENOSPC
    out.Commit();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x.bin"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_empty(small));
}

TEST(Artifact, StreamedWriterLeavesNothingWhenNotCommitted) {
  const std::string dir = TempDir("streamed_abandoned");
  const std::string path = dir + "/abandoned.bin";
  try {
    BinaryArtifactWriter out(path, "VMTEST02", 1, 16);
    for (int i = 0; i < 100; ++i) out.payload().Put<double>(i);  // some of it already on disk
    throw std::runtime_error("the producer failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_TRUE(fs::is_empty(dir));
  // An unwritable place: one InputError naming the file.
  try {
    BinaryArtifactWriter out(dir + "/no/such/dir/x.bin", "VMTEST02", 1);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/dir/x.bin"), std::string::npos) << e.what();
  }
}

TEST(Artifact, ManifestRoundTripAndVersionCheck) {
  const std::string dir = TempDir("manifest");
  Manifest m;
  m.stage = "features";
  m.format_version = 2;
  m.config_hash = "abc";
  m.counts["frames"] = 10;
  WriteManifest(dir, m);
  EXPECT_EQ(ReadManifest(dir, "features", 2).counts.at("frames"), 10);
  EXPECT_THROW(ReadManifest(dir, "features", 3), InputError);
  EXPECT_THROW(ReadManifest(dir, "track", 2), InputError);
  EXPECT_TRUE(ManifestMatches(dir, m));
  m.config_hash = "abd";
  EXPECT_FALSE(ManifestMatches(dir, m));
}

TEST(Artifact, StagingDirLeavesNothingWithoutCommit) {
  const std::string base = TempDir("staging");
  const std::string out = base + "/out";
  {
    StagingDir stage(out);
    std::ofstream(stage.File("a.txt")) << "x";
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::is_empty(base));
  {
    StagingDir stage(out);
    std::ofstream(stage.File("a.txt")) << "first";
    stage.Commit();
  }
  {
    StagingDir stage(out);
    std::ofstream(stage.File("b.txt")) << "second";
    stage.Commit();
  }
  EXPECT_FALSE(fs::exists(out + "/a.txt"));
  EXPECT_TRUE(fs::exists(out + "/b.txt"));
}

}  // namespace
}  // namespace vismap
