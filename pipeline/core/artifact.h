// Artifact I/O shared by every stage (DESIGN.md, "The staged pipeline").
//
// - Every artifact folder holds a manifest.json: stage, format version, config hash, input
//   hashes, counts, timings, tool version.
// - Writes go to a temporary name and are renamed into place (AtomicWriteFile, StagingDir),
//   so an interrupted run leaves the previous state intact.
// - Bulk data is a binary container: magic (8 bytes), format version, payload size, payload,
//   FNV-1a checksum of the payload. Readers check all four.
#pragma once

#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "pipeline/core/config.h"
#include "pipeline/core/hash.h"

namespace vismap {

struct Manifest {
  std::string stage;
  int format_version = 1;
  std::string config_hash;
  std::map<std::string, std::string> input_hashes;  // name -> hash (of an input manifest or file)
  std::map<std::string, int64_t> counts;
  std::map<std::string, double> timings_s;  // wall time per sub-step, seconds
  std::string tool_version;
  Json extra = Json::object();

  Json ToJson() const;
  static Manifest FromJson(const Json& j, const std::string& source);
};

// Writes `bytes` to `path` through `path.tmp` and rename(2).
void AtomicWriteFile(const std::string& path, const std::string& bytes);
void WriteJsonFile(const std::string& path, const Json& json);  // atomic, 2-space indent

void WriteManifest(const std::string& dir, const Manifest& manifest);
// Reads DIR/manifest.json and checks stage and version; InputError naming the file otherwise.
Manifest ReadManifest(const std::string& dir, const std::string& expected_stage,
                      int expected_version);
// True when DIR/manifest.json exists, is of the stage and version and has this config and
// inputs: the stage may be skipped.
bool ManifestMatches(const std::string& dir, const Manifest& wanted);

// A folder built under a temporary sibling name and renamed over `final_dir` on Commit().
// Destroyed without Commit(), it removes the temporary folder: nothing half-written.
class StagingDir {
 public:
  explicit StagingDir(std::string final_dir);
  ~StagingDir();
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;

  const std::string& path() const { return temp_dir_; }
  std::string File(const std::string& name) const { return temp_dir_ + "/" + name; }
  void Commit();

 private:
  std::string final_dir_;
  std::string temp_dir_;
  bool committed_ = false;
};

// Little-endian byte buffer for binary artifacts. With a sink (BinaryArtifactWriter), the
// bytes are handed to it and dropped whenever they pass the threshold: a streamed artifact
// never holds its whole payload in memory.
class ByteWriter {
 public:
  template <typename T>
  void Put(const T& value) {
    static_assert(std::is_trivially_copyable<T>::value, "POD only");
    const size_t at = bytes_.size();
    bytes_.resize(at + sizeof(T));
    std::memcpy(&bytes_[at], &value, sizeof(T));
    if (sink_ && bytes_.size() >= flush_threshold_) Flush();
  }
  template <typename T>
  void PutVector(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable<T>::value, "POD only");
    Put<uint64_t>(values.size());
    const size_t at = bytes_.size();
    bytes_.resize(at + values.size() * sizeof(T));
    if (!values.empty()) std::memcpy(&bytes_[at], values.data(), values.size() * sizeof(T));
    if (sink_ && bytes_.size() >= flush_threshold_) Flush();
  }
  void PutString(const std::string& s);
  // The bytes not yet handed to the sink (all of them without one).
  const std::string& bytes() const { return bytes_; }

  void SetSink(std::function<void(const std::string&)> sink, size_t flush_threshold);
  void Flush();  // hands the pending bytes to the sink (if any) and clears them

 private:
  std::string bytes_;
  std::function<void(const std::string&)> sink_;
  size_t flush_threshold_ = 0;
};

class ByteReader {
 public:
  ByteReader(const std::string& bytes, std::string source) : bytes_(bytes), source_(std::move(source)) {}
  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable<T>::value, "POD only");
    Need(sizeof(T));
    T value;
    std::memcpy(&value, &bytes_[pos_], sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  template <typename T>
  std::vector<T> GetVector() {
    const uint64_t n = Get<uint64_t>();
    if (n > (bytes_.size() - pos_) / sizeof(T)) Truncated();
    std::vector<T> values(n);
    if (n) std::memcpy(values.data(), &bytes_[pos_], n * sizeof(T));
    pos_ += n * sizeof(T);
    return values;
  }
  std::string GetString();
  bool AtEnd() const { return pos_ == bytes_.size(); }

 private:
  void Need(size_t n) {
    if (bytes_.size() - pos_ < n) Truncated();
  }
  [[noreturn]] void Truncated() const;
  const std::string& bytes_;
  std::string source_;
  size_t pos_ = 0;
};

// Writes the container (atomically). `magic` must be exactly 8 characters.
void WriteBinaryArtifact(const std::string& path, const std::string& magic, uint32_t version,
                         const std::string& payload);

// The same container, streamed: the payload is written to PATH.tmp.PID as it is produced
// (through payload(), flushed every `flush_bytes`), the checksum is updated on the way, and
// Commit() writes the size and checksum and renames the file into place. The bytes equal
// WriteBinaryArtifact's for the same payload; the memory is the flush buffer, not the payload
// (a whole-path map.bin is hundreds of MB, issue 12). Destroyed uncommitted, it removes the
// temporary file.
//   BinaryArtifactWriter out(path, "VMMAP001", 2);
//   out.payload().Put<uint64_t>(n); ...
//   out.Commit();
class BinaryArtifactWriter {
 public:
  BinaryArtifactWriter(std::string path, const std::string& magic, uint32_t version,
                       size_t flush_bytes = size_t{4} << 20);
  ~BinaryArtifactWriter();
  BinaryArtifactWriter(const BinaryArtifactWriter&) = delete;
  BinaryArtifactWriter& operator=(const BinaryArtifactWriter&) = delete;

  ByteWriter& payload() { return payload_; }
  // Appends bytes to the payload after what payload() holds, without copying them.
  void Append(const char* data, size_t size);
  void Commit();

 private:
  void WritePayload(const char* data, size_t size);
  void WriteAll(const char* data, size_t size);  // InputError naming the file on failure
  [[noreturn]] void Fail(int error);              // closes, removes the temporary file, throws

  std::string path_, temp_;
  int fd_ = -1;
  uint64_t payload_size_ = 0;
  Fnv1a64 checksum_;
  ByteWriter payload_;
  bool committed_ = false;
};
// Reads and checks magic, version and checksum; returns the payload.
std::string ReadBinaryArtifact(const std::string& path, const std::string& magic,
                               uint32_t expected_version);

std::string ReadFileBytes(const std::string& path);

}  // namespace vismap
