#include "pipeline/core/artifact.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "pipeline/core/errors.h"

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
