#include "pipeline/stages/features_stage.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>
#include <utility>

#include "datasets/dataset.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/hash.h"
#include "pipeline/core/log.h"
#include "pipeline/core/output_folder.h"
#include "pipeline/core/parallel_slices.h"
#include "pipeline/core/version.h"
#include "pipeline/stages/features_feed.h"
#include "pipeline/stages/input_hash.h"

namespace vismap::stages {
namespace fs = std::filesystem;
namespace {

constexpr const char* kStage = "features";
constexpr int kManifestVersion = kFeaturesManifestVersion;

}  // namespace

std::string FeaturesInputsHash(const std::string& descriptor, const std::string& segment,
                               const StereoDataset& dataset, int frames) {
  Fnv1a64 h;
  h.Update(ReadFileBytes(descriptor));
  h.Update(segment);
  h.Update(DatasetFramesHash(dataset, frames));
  return h.HexDigest();
}

namespace {

// True when `path` holds a readable frame file (checksum and version verified).
bool FrameFileValid(const std::string& path) {
  if (!fs::exists(path)) return false;
  try {
    ReadBinaryArtifact(path, features::kFrameFeaturesMagic, features::kFrameFeaturesVersion);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// The frame file's bytes: without the corner descriptors when the options keep them in memory
// only (`frame` holds them again on return, for the tracker beside the stage).
std::string SerializeAsStored(features::FrameFeatures* frame, const features::FeatureOptions& options) {
  if (!options.CornerDescriptorsInMemoryOnly()) return features::SerializeFrameFeatures(*frame);
  cv::Mat kept[2];  // swapped out and back: no frame copied
  std::swap(kept[0], frame->left.corner_descriptors);
  std::swap(kept[1], frame->right.corner_descriptors);
  std::string bytes = features::SerializeFrameFeatures(*frame);
  std::swap(kept[0], frame->left.corner_descriptors);
  std::swap(kept[1], frame->right.corner_descriptors);
  return bytes;
}

}  // namespace

int FeaturesFrameCount(const StereoDataset& dataset, int max_frames) {
  const int all = static_cast<int>(dataset.frames().size());
  return max_frames > 0 ? std::min(max_frames, all) : all;
}

Manifest WantedFeaturesManifest(const std::string& descriptor, const StereoDataset& dataset,
                                const FeaturesStageOptions& options) {
  Manifest wanted;
  wanted.stage = kStage;
  wanted.format_version = kManifestVersion;
  wanted.config_hash = HashHex(options.features.ToJson().dump());
  wanted.input_hashes["dataset"] = FeaturesInputsHash(descriptor, options.segment, dataset,
                                                      FeaturesFrameCount(dataset, options.max_frames));
  wanted.tool_version = ToolVersion();
  return wanted;
}

bool FeaturesStageUpToDate(const std::string& descriptor, const std::string& run_dir,
                           const FeaturesStageOptions& options) {
  if (options.force) return false;
  const std::unique_ptr<StereoDataset> dataset = OpenDataset(descriptor, options.segment);
  return ManifestMatches(run_dir + "/features", WantedFeaturesManifest(descriptor, *dataset, options));
}

std::string FeaturesFramePath(const std::string& features_dir, int frame_index) {
  char name[32];
  std::snprintf(name, sizeof(name), "frames/%06d.bin", frame_index);
  return features_dir + "/" + name;
}

features::FrameFeatures ReadFeaturesFrame(const std::string& features_dir, int frame_index) {
  const std::string path = FeaturesFramePath(features_dir, frame_index);
  return features::ParseFrameFeatures(
      ReadBinaryArtifact(path, features::kFrameFeaturesMagic, features::kFrameFeaturesVersion), path);
}

FeaturesStageSummary RunFeaturesStage(const std::string& descriptor, const std::string& run_dir,
                                      const FeaturesStageOptions& options, FeaturesFeed* feed) {
  std::string error;
  if (!options.features.Check(&error)) throw InputError("features options: " + error);
  Stopwatch total;
  const std::unique_ptr<StereoDataset> dataset = OpenDataset(descriptor, options.segment);
  if (options.max_frames < 0) throw InputError("features options: max_frames must be >= 0");
  const int n = FeaturesFrameCount(*dataset, options.max_frames);
  if (n == 0) ThrowInputError(descriptor, 0, "the dataset selection has no frames");
  const Manifest wanted = WantedFeaturesManifest(descriptor, *dataset, options);

  const std::string final_dir = run_dir + "/features";
  FeaturesStageSummary summary;
  summary.frames = n;
  if (!options.force && ManifestMatches(final_dir, wanted)) {
    LogInfo("features: up to date in " + final_dir + " (use --force to recompute)");
    summary.skipped = summary.completed = true;
    return summary;
  }
  if (fs::exists(final_dir + "/manifest.json"))
    LogWarning("features: " + final_dir + " was made with another configuration or input; recomputing");

  // Resume from an interrupted run only when it was made with the same config and inputs.
  const std::string partial = run_dir + "/features.partial";
  const Json stamp = {{"config_hash", wanted.config_hash}, {"inputs", wanted.input_hashes.at("dataset")}};
  const std::string stamp_path = partial + "/resume.json";
  bool resume = false;
  if (fs::exists(stamp_path)) {
    try {
      resume = ReadJsonFile(stamp_path) == stamp;
    } catch (const InputError&) {
      resume = false;
    }
  }
  // A killed run leaves frames/NNNNNN.bin.tmp.<pid>: never resumed from, never promoted.
  if (resume) RemoveStaleTemporaries(partial);
  if (!resume) {
    fs::remove_all(partial);
    fs::create_directories(partial + "/frames");
    WriteJsonFile(stamp_path, stamp);
  }

  std::vector<int> todo;
  std::vector<char> reused(n, 0);
  for (int i = 0; i < n; ++i) {
    if (resume && FrameFileValid(FeaturesFramePath(partial, i))) {
      ++summary.reused;
      reused[i] = 1;
    } else {
      todo.push_back(i);
    }
  }
  if (summary.reused > 0) LogInfo("features: resuming, " + std::to_string(summary.reused) + " frames already done");
  // With a feed every frame goes to the tracker in order, the resumed ones read back.
  std::vector<int> visit = todo;
  if (feed) {
    visit.resize(n);
    for (int i = 0; i < n; ++i) visit[i] = i;
  }

  const int threads = std::max(
      1, std::min(ThreadsOrAllCores(options.threads), static_cast<int>(std::max<size_t>(1, visit.size()))));
  const int previous_cv_threads = cv::getNumThreads();
  cv::setNumThreads(1);  // parallel over frames, not inside OpenCV: no oversubscription
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;  // guards progress, error and timings
  std::exception_ptr failure;
  std::vector<double> frame_ms(n, 0.0);
  std::vector<int64_t> surf_count(n, 0), corner_count(n, 0);
  // Beside the track stage (a feed) the tracker's progress line is the one drawn.
  Progress progress("features", static_cast<int64_t>(todo.size()), "frames", feed ? nullptr : stderr);
  // right_camera "keyframes": the right image is neither decoded nor featured here; the
  // tracker does both at its keyframes (frame.h, WithRightImage).
  const bool left_only = options.features.right_camera_keyframes_only;
  auto load_images = [&](int i, FeedFrame* item) {
    if (left_only) {
      dataset->LoadImage(i, 0, &item->image[0]);
    } else {
      dataset->LoadFrame(i, &item->image[0], &item->image[1]);
    }
  };
  // Beside the tracker the first worker always computes; the others only while the workers are
  // fewer than half the feed's frames ahead of the tracker (a variant whose features cost less
  // than its tracking needs one worker, and the second core is the tracker's at its keyframes).
  // Which worker computes which frame changes no byte.
  auto worker = [&](int worker_index) {
    while (!stop) {
      if (feed && worker_index > 0 && !feed->WaitUntilBehind([&] { return next.load(); })) return;
      const int k = next.fetch_add(1);
      if (k >= static_cast<int>(visit.size())) return;
      if (!feed && options.stop_after >= 0 && k >= options.stop_after) {
        stop = true;
        return;
      }
      const int i = visit[k];
      try {
        const bool to_feed = feed && feed->WaitForRoom(i);
        if (feed && feed->cancelled()) {
          stop = true;  // the tracker failed: what is done stays in features.partial/
          return;
        }
        Stopwatch watch;
        FeedFrame item;
        features::FrameFeatures& frame = item.features;
        const std::string path = FeaturesFramePath(partial, i);
        if (reused[i]) {
          frame = ReadFeaturesFrame(partial, i);
        } else {
          load_images(i, &item);
          frame.frame_index = i;
          frame.timestamp = dataset->frames()[i].timestamp;
          frame.left = features::ComputeCameraFeatures(item.image[0], options.features, false);
          if (!left_only)
            frame.right = features::ComputeCameraFeatures(item.image[1], options.features, true);
          WriteBinaryArtifact(path, features::kFrameFeaturesMagic, features::kFrameFeaturesVersion,
                              SerializeAsStored(&frame, options.features));
        }
        const double ms = watch.Seconds() * 1e3;
        surf_count[i] = static_cast<int64_t>(frame.left.surf.size() + frame.right.surf.size());
        corner_count[i] = static_cast<int64_t>(frame.left.corners.size() + frame.right.corners.size());
        if (to_feed) {
          if (reused[i]) load_images(i, &item);
          feed->Put(i, std::move(item));
        }
        if (reused[i]) continue;
        std::lock_guard<std::mutex> lock(mutex);
        frame_ms[i] = ms;
        ++done;
        progress.Tick();
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
        stop = true;
        if (feed) feed->Fail(failure);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker, t);
  for (std::thread& t : pool) t.join();
  progress.Done();
  cv::setNumThreads(previous_cv_threads);
  if (failure) std::rethrow_exception(failure);  // finished frames stay in features.partial/

  summary.computed = done;
  summary.seconds = total.Seconds();
  std::vector<double> computed_ms;
  for (int i : todo)
    if (frame_ms[i] > 0.0) computed_ms.push_back(frame_ms[i]);
  double sum_ms = 0.0;
  for (double v : computed_ms) sum_ms += v;
  summary.mean_frame_ms = computed_ms.empty() ? 0.0 : sum_ms / computed_ms.size();
  if (summary.reused + summary.computed < n) {
    LogInfo("features: stopped after " + std::to_string(summary.computed) + " new frames; rerun to resume");
    return summary;
  }

  // Counts and the manifest, then the folder replaces the previous result in one rename.
  int64_t surf_total = 0, corner_total = 0;
  for (int i = 0; i < n; ++i) {
    if (reused[i] && !feed) {  // resumed frames not visited above
      const features::FrameFeatures f = ReadFeaturesFrame(partial, i);
      surf_count[i] = static_cast<int64_t>(f.left.surf.size() + f.right.surf.size());
      corner_count[i] = static_cast<int64_t>(f.left.corners.size() + f.right.corners.size());
    }
    surf_total += surf_count[i];
    corner_total += corner_count[i];
  }
  Manifest manifest = wanted;
  manifest.counts["frames"] = n;
  manifest.counts["surf_keypoints"] = surf_total;
  manifest.counts["corners"] = corner_total;
  // The workers asked for, not those a resume with few frames left needed: a resumed run's
  // manifest equals an uninterrupted one's (the kill -9 test compares them).
  manifest.counts["threads"] = ThreadsOrAllCores(options.threads);
  manifest.timings_s["total"] = summary.seconds;
  manifest.timings_s["mean_frame"] = summary.mean_frame_ms / 1e3;
  manifest.extra["config"] = options.features.ToJson();
  manifest.extra["dataset"] = dataset->name();
  manifest.extra["frame_file"] = "frames/NNNNNN.bin";
  manifest.extra["frame_magic"] = features::kFrameFeaturesMagic;
  manifest.extra["frame_version"] = features::kFrameFeaturesVersion;
  fs::remove(stamp_path);
  WriteManifest(partial, manifest);
  fs::remove_all(final_dir);
  fs::rename(partial, final_dir);
  summary.completed = true;
  char line[160];
  std::snprintf(line, sizeof(line), "features: %d frames (%d computed, %d resumed) in %.1f s, %.1f ms a frame, %d threads",
                n, summary.computed, summary.reused, summary.seconds, summary.mean_frame_ms, threads);
  LogInfo(line);
  return summary;
}

}  // namespace vismap::stages
