#include "pipeline/core/artifact.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pipeline/core/errors.h"
#include "pipeline/core/hash.h"
#include "pipeline/core/output_folder.h"

namespace fs = std::filesystem;

namespace vismap {

Json Manifest::ToJson() const {
  Json j;
  j["stage"] = stage;
  j["format_version"] = format_version;
  j["config_hash"] = config_hash;
  j["input_hashes"] = input_hashes;
  j["counts"] = counts;
  j["timings_s"] = timings_s;
  j["tool_version"] = tool_version;
  j["extra"] = extra;
  return j;
}

// An integer, or an object of integers (Manifest::counts).
static bool HoldsIntegers(const Json& value) {
  if (value.is_number_integer()) return true;
  if (!value.is_object()) return false;
  for (const Json& e : value) {
    if (!e.is_number_integer()) return false;
  }
  return true;
}

Manifest Manifest::FromJson(const Json& j, const std::string& source) {
  Manifest m;
  // nlohmann's get<int>() of a floating-point value beyond the integer's range is undefined
  // behaviour (docs/fuzzing.md): the integer fields are type-checked first.
  for (const char* key : {"format_version", "counts"}) {
    if (j.is_object() && j.contains(key) && !HoldsIntegers(j[key]))
      ThrowInputError(source, 0, std::string("malformed manifest: '") + key + "' must hold integers");
  }
  try {
    m.stage = j.at("stage").get<std::string>();
    m.format_version = j.at("format_version").get<int>();
    m.config_hash = j.value("config_hash", "");
    m.input_hashes = j.value("input_hashes", std::map<std::string, std::string>{});
    m.counts = j.value("counts", std::map<std::string, int64_t>{});
    m.timings_s = j.value("timings_s", std::map<std::string, double>{});
    m.tool_version = j.value("tool_version", "");
    m.extra = j.value("extra", Json::object());
  } catch (const Json::exception& e) {
    ThrowInputError(source, 0, std::string("malformed manifest: ") + e.what());
  }
  return m;
}

// write(2) until all is written; 0, or the errno (ENOSPC for a write that wrote nothing).
// POSIX calls, so that a full disk (ENOSPC at write or close) is seen and named.
static int WriteFully(int fd, const char* data, size_t size) {
  size_t written = 0;
  while (written < size) {
    const ssize_t n = ::write(fd, data + written, size - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return n < 0 ? errno : ENOSPC;
    written += static_cast<size_t>(n);
  }
  return 0;
}

// rename(2) of a finished temporary file over `path`; on failure the temporary goes and the
// error names `path`.
static void RenameIntoPlace(const std::string& temp, const std::string& path) {
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp.c_str());
    ThrowInputError(path, 0,
                    std::string("cannot rename temporary file into place (") + std::strerror(error) + ")");
  }
}

void AtomicWriteFile(const std::string& path, const std::string& bytes) {
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) ThrowInputError(path, 0, std::string("cannot write file (") + std::strerror(errno) + ")");
  int error = WriteFully(fd, bytes.data(), bytes.size());
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) {
    ::unlink(temp.c_str());
    ThrowInputError(path, 0, std::string("write failed (") + std::strerror(error) + ")");
  }
  RenameIntoPlace(temp, path);
}

void WriteJsonFile(const std::string& path, const Json& json) {
  AtomicWriteFile(path, json.dump(2) + "\n");
}

void WriteManifest(const std::string& dir, const Manifest& manifest) {
  WriteJsonFile(dir + "/manifest.json", manifest.ToJson());
}

Manifest ReadManifest(const std::string& dir, const std::string& expected_stage,
                      int expected_version) {
  const std::string path = dir + "/manifest.json";
  if (!fs::exists(path)) ThrowInputError(path, 0, "missing manifest (run the '" + expected_stage + "' stage first)");
  const Manifest m = Manifest::FromJson(ReadJsonFile(path), path);
  if (m.stage != expected_stage)
    ThrowInputError(path, 0, "is a '" + m.stage + "' artifact, expected '" + expected_stage + "'");
  if (m.format_version != expected_version)
    ThrowInputError(path, 0, "format version " + std::to_string(m.format_version) + ", this vismap reads version " +
                                 std::to_string(expected_version) + " (rerun the stage with --force)");
  return m;
}

bool ManifestMatches(const std::string& dir, const Manifest& wanted) {
  const std::string path = dir + "/manifest.json";
  if (!fs::exists(path)) return false;
  try {
    const Manifest m = Manifest::FromJson(ReadJsonFile(path), path);
    return m.stage == wanted.stage && m.format_version == wanted.format_version &&
           m.config_hash == wanted.config_hash && m.input_hashes == wanted.input_hashes;
  } catch (const InputError&) {
    return false;
  }
}

StagingDir::StagingDir(std::string final_dir) : final_dir_(std::move(final_dir)) {
  while (final_dir_.size() > 1 && final_dir_.back() == '/') final_dir_.pop_back();
  temp_dir_ = final_dir_ + ".partial." + std::to_string(::getpid());
  RemoveStaleSiblings(final_dir_);  // what a killed process left
  std::error_code ec;
  fs::remove_all(temp_dir_, ec);
  const fs::path parent = fs::path(final_dir_).parent_path();
  if (!parent.empty()) fs::create_directories(parent, ec);
  if (!fs::create_directories(temp_dir_, ec) || ec)
    ThrowInputError(final_dir_, 0, "cannot create output folder (" + ec.message() + ")");
}

StagingDir::~StagingDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_dir_, ec);
  }
}

void StagingDir::Commit() {
  std::error_code ec;
  const std::string old_dir = final_dir_ + ".old." + std::to_string(::getpid());
  const bool had_old = fs::exists(final_dir_);
  if (had_old) {
    fs::rename(final_dir_, old_dir, ec);
    if (ec) ThrowInputError(final_dir_, 0, "cannot replace existing folder (" + ec.message() + ")");
  }
  fs::rename(temp_dir_, final_dir_, ec);
  if (ec) {
    if (had_old) fs::rename(old_dir, final_dir_, ec);
    ThrowInputError(final_dir_, 0, "cannot move output folder into place");
  }
  if (had_old) fs::remove_all(old_dir, ec);
  committed_ = true;
}

void ByteWriter::PutString(const std::string& s) {
  Put<uint64_t>(s.size());
  bytes_ += s;
  if (sink_ && bytes_.size() >= flush_threshold_) Flush();
}

void ByteWriter::SetSink(std::function<void(const std::string&)> sink, size_t flush_threshold) {
  sink_ = std::move(sink);
  flush_threshold_ = flush_threshold;
}

void ByteWriter::Flush() {
  if (!sink_ || bytes_.empty()) return;
  sink_(bytes_);
  bytes_.clear();
}

std::string ByteReader::GetString() {
  const uint64_t n = Get<uint64_t>();
  if (n > bytes_.size() - pos_) Truncated();
  std::string s = bytes_.substr(pos_, n);
  pos_ += n;
  return s;
}

void ByteReader::Truncated() const { ThrowInputError(source_, 0, "truncated binary artifact"); }

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) ThrowInputError(path, 0, "cannot open file");
  // Sized once from the file's length: no stream buffer and no copy of it (a whole-path
  // map.bin is hundreds of MB).
  const std::streamoff size = in.tellg();
  if (size < 0) ThrowInputError(path, 0, "cannot read file");
  std::string bytes(static_cast<size_t>(size), '\0');
  in.seekg(0);
  if (size > 0 && !in.read(bytes.data(), size)) ThrowInputError(path, 0, "cannot read file");
  return bytes;
}

void WriteBinaryArtifact(const std::string& path, const std::string& magic, uint32_t version,
                         const std::string& payload) {
  VISMAP_CHECK(magic.size() == 8, "magic must be 8 bytes");
  BinaryArtifactWriter out(path, magic, version);
  out.Append(payload.data(), payload.size());
  out.Commit();
}

BinaryArtifactWriter::BinaryArtifactWriter(std::string path, const std::string& magic, uint32_t version,
                                           size_t flush_bytes)
    : path_(std::move(path)), temp_(path_ + ".tmp." + std::to_string(::getpid())) {
  VISMAP_CHECK(magic.size() == 8, "magic must be 8 bytes");
  fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) ThrowInputError(path_, 0, std::string("cannot write file (") + std::strerror(errno) + ")");
  ByteWriter header;
  header.Put<uint32_t>(version);
  header.Put<uint64_t>(0);  // the payload size, written by Commit()
  WriteAll(magic.data(), magic.size());
  WriteAll(header.bytes().data(), header.bytes().size());
  payload_.SetSink([this](const std::string& bytes) { WritePayload(bytes.data(), bytes.size()); }, flush_bytes);
}

BinaryArtifactWriter::~BinaryArtifactWriter() {
  if (committed_) return;
  if (fd_ >= 0) ::close(fd_);
  ::unlink(temp_.c_str());
}

void BinaryArtifactWriter::Append(const char* data, size_t size) {
  payload_.Flush();
  WritePayload(data, size);
}

void BinaryArtifactWriter::WritePayload(const char* data, size_t size) {
  checksum_.Update(data, size);
  payload_size_ += size;
  WriteAll(data, size);
}

void BinaryArtifactWriter::WriteAll(const char* data, size_t size) {
  if (const int error = WriteFully(fd_, data, size)) Fail(error);
}

void BinaryArtifactWriter::Fail(int error) {
  ::close(fd_);
  fd_ = -1;
  ::unlink(temp_.c_str());
  committed_ = true;  // nothing left for the destructor
  ThrowInputError(path_, 0, std::string("write failed (") + std::strerror(error) + ")");
}

void BinaryArtifactWriter::Commit() {
  VISMAP_CHECK(!committed_, "binary artifact committed twice");
  payload_.Flush();
  ByteWriter tail;
  tail.Put<uint64_t>(checksum_.Digest());
  WriteAll(tail.bytes().data(), tail.bytes().size());
  ByteWriter size;
  size.Put<uint64_t>(payload_size_);
  if (::pwrite(fd_, size.bytes().data(), size.bytes().size(), 12) != static_cast<ssize_t>(size.bytes().size()))
    Fail(errno != 0 ? errno : EIO);
  if (::close(fd_) != 0) {
    fd_ = -1;
    const int error = errno;
    ::unlink(temp_.c_str());
    committed_ = true;
    ThrowInputError(path_, 0, std::string("write failed (") + std::strerror(error) + ")");
  }
  fd_ = -1;
  committed_ = true;  // renamed, or removed by RenameIntoPlace: nothing left for the destructor
  RenameIntoPlace(temp_, path_);
}

std::string ReadBinaryArtifact(const std::string& path, const std::string& magic,
                               uint32_t expected_version) {
  std::string bytes = ReadFileBytes(path);
  if (bytes.size() < 8 + 4 + 8 + 8) ThrowInputError(path, 0, "too short for a vismap binary artifact");
  if (bytes.compare(0, 8, magic) != 0) ThrowInputError(path, 0, "wrong magic (expected '" + magic + "')");
  uint32_t version;
  uint64_t size;
  std::memcpy(&version, &bytes[8], 4);
  std::memcpy(&size, &bytes[12], 8);
  if (version != expected_version)
    ThrowInputError(path, 0, "format version " + std::to_string(version) + ", expected " + std::to_string(expected_version));
  if (size != bytes.size() - 28) ThrowInputError(path, 0, "truncated binary artifact");
  uint64_t checksum;
  std::memcpy(&checksum, &bytes[20 + size], 8);
  Fnv1a64 h;
  h.Update(bytes.data() + 20, size);
  if (h.Digest() != checksum) ThrowInputError(path, 0, "checksum mismatch (corrupt file)");
  // The payload in place (no second copy of a large file).
  bytes.resize(20 + size);
  bytes.erase(0, 20);
  return bytes;
}

}  // namespace vismap
