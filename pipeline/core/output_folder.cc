#include "pipeline/core/output_folder.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <system_error>

#include "pipeline/core/artifact.h"
#include "pipeline/core/config.h"
#include "pipeline/core/errors.h"

namespace fs = std::filesystem;

namespace vismap {
namespace {

// "a/b/../c" and "a/c" compare equal; paths that do not exist yet are normalized lexically.
fs::path Normal(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) p = fs::absolute(path).lexically_normal();
  return p;
}

bool IsInside(const fs::path& file, const fs::path& dir) {
  auto f = file.begin();
  for (auto d = dir.begin(); d != dir.end(); ++d, ++f) {
    if (d->empty()) continue;  // trailing separator
    if (f == file.end() || *f != *d) return false;
  }
  return true;
}

std::string ManifestStage(const fs::path& manifest) {
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec)) return "";
  try {
    const Json j = ReadJsonFile(manifest.string());
    return j.is_object() && j.contains("stage") && j["stage"].is_string() ? j["stage"].get<std::string>()
                                                                          : "";
  } catch (const std::exception&) {
    return "";
  }
}

bool ProcessAlive(long pid) {
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

// Empty, or holding only empty files: nothing to lose (`vismap run --out R > R/run.log`
// creates R/run.log before vismap starts).
bool IsEmptyFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    std::error_code size_ec;
    if (!it->is_regular_file(size_ec) || it->file_size(size_ec) != 0) return false;
  }
  return !ec;
}

}  // namespace

void WriteOwnerMarker(const std::string& dir, const std::string& kind) {
  WriteJsonFile(dir + "/" + kOwnerMarker, Json{{"kind", kind}, {"written_by", "vismap"}});
}

std::string OwnerKind(const std::string& dir) {
  const fs::path d(dir);
  std::error_code ec;
  const fs::path marker = d / kOwnerMarker;
  if (fs::is_regular_file(marker, ec)) {
    try {
      const Json j = ReadJsonFile(marker.string());
      if (j.is_object() && j.contains("kind") && j["kind"].is_string()) return j["kind"].get<std::string>();
    } catch (const std::exception&) {
    }
    return "";
  }
  // Written before markers existed: recognise the artifacts themselves.
  if (ManifestStage(d / "manifest.json") == "eval") return "eval";
  if (fs::is_regular_file(d / "run.json", ec) ||
      ManifestStage(d / "features" / "manifest.json") == "features" ||
      ManifestStage(d / "local_ba" / "manifest.json") == "local_ba")
    return "run";
  try {
    if (fs::is_regular_file(d / "world.json", ec) &&
        ReadJsonFile((d / "world.json").string()).value("/generator/tool"_json_pointer, "") == "vismap synth")
      return "dataset";
  } catch (const std::exception&) {
  }
  return "";
}

void CheckOutputFolder(const OutputRequest& r) {
  VISMAP_CHECK(!r.kind.empty(), "an output kind");
  if (r.path.empty()) ThrowInputError("--out", 0, "must not be empty");
  const std::string hint = " (choose another --out, or pass --overwrite to replace it)";
  std::error_code ec;
  const fs::file_status status = fs::status(r.path, ec);
  if (!fs::exists(status)) return;
  if (r.overwrite) return;
  if (!fs::is_directory(status)) ThrowInputError(r.path, 0, "exists and is not a folder" + hint);
  const fs::path out = Normal(r.path);
  for (const std::string& input : r.inputs) {
    if (!input.empty() && IsInside(Normal(input), out))
      ThrowInputError(r.path, 0, "holds this command's input " + input + hint);
  }
  if (IsEmptyFolder(r.path)) return;
  const std::string owner = OwnerKind(r.path);
  if (owner.empty()) ThrowInputError(r.path, 0, "is a non-empty folder vismap did not write" + hint);
  if (owner != r.kind)
    ThrowInputError(r.path, 0, "holds a vismap " + owner + " folder, not a " + r.kind + " folder" + hint);
}

void ClaimOutputFolder(const OutputRequest& r) {
  CheckOutputFolder(r);
  std::error_code ec;
  if (fs::exists(r.path, ec) && !fs::is_directory(r.path, ec)) {
    fs::remove(r.path, ec);  // only reached under --overwrite
    if (ec) ThrowInputError(r.path, 0, "cannot replace the file (" + ec.message() + ")");
  }
  fs::create_directories(r.path, ec);
  if (ec || !fs::is_directory(r.path))
    ThrowInputError(r.path, 0, "cannot create the folder (" + ec.message() + ")");
  if (OwnerKind(r.path) != r.kind) WriteOwnerMarker(r.path, r.kind);
  RemoveStaleTemporaries(r.path);
}

void CheckOutputFile(const std::string& path, const std::vector<std::string>& inputs) {
  if (path.empty()) ThrowInputError("--out", 0, "must not be empty");
  std::error_code ec;
  if (fs::is_directory(path, ec)) ThrowInputError(path, 0, "is a folder; --out names the file to write");
  if (!fs::exists(path, ec)) return;
  const fs::path out = Normal(path);
  for (const std::string& input : inputs)
    if (!input.empty() && Normal(input) == out)
      ThrowInputError(path, 0, "is this command's input; choose another --out");
}

bool IsTemporaryName(const std::string& name, long* pid) {
  const size_t dot = name.rfind('.');
  if (dot == std::string::npos || dot + 1 == name.size()) return false;
  for (size_t i = dot + 1; i < name.size(); ++i)
    if (name[i] < '0' || name[i] > '9') return false;
  if (name.size() - dot - 1 > 9) return false;
  const std::string head = name.substr(0, dot);
  bool tagged = false;
  for (const char* tag : {".tmp", ".partial", ".old"}) {
    const std::string t(tag);
    if (head.size() > t.size() && head.compare(head.size() - t.size(), t.size(), t) == 0) tagged = true;
  }
  if (!tagged) return false;
  if (pid) *pid = std::stol(name.substr(dot + 1));
  return true;
}

int RemoveStaleTemporaries(const std::string& dir, bool own_pid_is_stale) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  std::vector<fs::path> stale;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    long pid = 0;
    if (!IsTemporaryName(it->path().filename().string(), &pid)) continue;
    const bool own = pid == static_cast<long>(::getpid());
    if (own ? own_pid_is_stale : !ProcessAlive(pid)) {
      stale.push_back(it->path());
      if (it->is_directory(ec)) it.disable_recursion_pending();
    }
  }
  int removed = 0;
  for (const fs::path& p : stale) removed += fs::remove_all(p, ec) > 0;
  return removed;
}

void RemoveStaleSiblings(const std::string& path) {
  const fs::path p(path);
  const fs::path parent = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  const std::string base = p.filename().string() + ".";
  std::error_code ec;
  if (base.size() < 2 || !fs::is_directory(parent, ec)) return;
  std::vector<fs::path> stale;
  for (auto it = fs::directory_iterator(parent, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    long pid = 0;
    if (name.compare(0, base.size(), base) != 0 || !IsTemporaryName(name, &pid)) continue;
    if (name.find('.', base.size()) != name.rfind('.')) continue;  // "NAME.tag.pid" only
    if (pid != static_cast<long>(::getpid()) && !ProcessAlive(pid)) stale.push_back(it->path());
  }
  for (const fs::path& s : stale) fs::remove_all(s, ec);
}

}  // namespace vismap
