#include "pipeline/stages/input_hash.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "pipeline/core/errors.h"
#include "pipeline/core/hash.h"

namespace vismap::stages {
namespace fs = std::filesystem;
namespace {

// (path, size, mtime) of every file: the memo's key. Missing files are left to the reader.
std::string StatKey(const std::vector<StereoFrameInfo>& frames, int n) {
  Fnv1a64 h;
  for (int i = 0; i < n; ++i) {
    for (const std::string* path : {&frames[i].left_path, &frames[i].right_path}) {
      std::error_code ec;
      const uintmax_t size = fs::file_size(*path, ec);
      const int64_t mtime = ec ? 0 : fs::last_write_time(*path, ec).time_since_epoch().count();
      h.Update(*path);
      h.Update(&size, sizeof(size));
      h.Update(&mtime, sizeof(mtime));
    }
  }
  return h.HexDigest();
}

}  // namespace

std::string DatasetFramesHash(const StereoDataset& dataset, int frames) {
  const std::vector<StereoFrameInfo>& all = dataset.frames();
  const int n = std::min<int>(frames, static_cast<int>(all.size()));
  static std::mutex memo_mutex;
  static std::map<std::string, std::string> memo;
  const std::string key = StatKey(all, n);
  {
    std::lock_guard<std::mutex> lock(memo_mutex);
    auto it = memo.find(key);
    if (it != memo.end()) return it->second;
  }
  std::vector<std::string> left(n), right(n);
  std::atomic<int> next{0};
  std::mutex error_mutex;
  std::string error;
  auto worker = [&] {
    for (int i = next++; i < n; i = next++) {
      try {
        left[i] = ContentHashFileHex(all[i].left_path);
        right[i] = ContentHashFileHex(all[i].right_path);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = e.what();
        next = n;
      }
    }
  };
  const int threads = std::max(1, std::min<int>(n, static_cast<int>(std::thread::hardware_concurrency())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (!error.empty()) throw InputError(error);
  Fnv1a64 h;
  h.Update(std::to_string(n));
  for (int i = 0; i < n; ++i) {
    h.Update(&all[i].index, sizeof(all[i].index));
    h.Update(&all[i].timestamp, sizeof(all[i].timestamp));
    h.Update(left[i]);
    h.Update(right[i]);
  }
  const std::string digest = h.HexDigest();
  std::lock_guard<std::mutex> lock(memo_mutex);
  memo[key] = digest;
  return digest;
}

std::string ManifestContentHash(const Manifest& manifest) {
  Json j;
  j["stage"] = manifest.stage;
  j["format_version"] = manifest.format_version;
  j["config_hash"] = manifest.config_hash;
  j["input_hashes"] = manifest.input_hashes;
  return HashHex(j.dump());
}

}  // namespace vismap::stages
