// `vismap run` with the features stage running ahead of the tracker (issue 12) against the
// sequential path (--threads 1: features, then track): the same feature files, trajectories,
// map and frame statuses byte for byte, and features for only --max-frames frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "datasets/synth/synth.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/stages/features_feed.h"
#include "pipeline/stages/features_stage.h"
#include "pipeline/stages/keyframe_inputs_ahead.h"
#include "pipeline/stages/run_stage.h"
#include "pipeline/stages/track_stage.h"
#include "tests/test_data.h"

namespace vismap {
namespace {
namespace fs = std::filesystem;

// A CSV without its timing columns (header "seconds" or ending in "_s": frames.csv, local_ba.csv).
std::string WithoutTimings(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (keep.empty())
      for (const std::string& h : cells)
        keep.push_back(h != "seconds" && !(h.size() > 2 && h.compare(h.size() - 2, 2, "_s") == 0));
    for (size_t i = 0; i < cells.size(); ++i)
      if (i >= keep.size() || keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

// Every file below RUN/<dir> except manifests (they hold timings and thread counts), CSVs
// without their timing columns.
std::vector<std::pair<std::string, std::string>> Files(const std::string& run, const std::string& dir) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& e : fs::recursive_directory_iterator(run + "/" + dir)) {
    if (!e.is_regular_file() || e.path().filename() == "manifest.json") continue;
    std::string bytes = ReadFileBytes(e.path().string());
    if (e.path().extension() == ".csv") bytes = WithoutTimings(bytes);
    out.emplace_back(fs::relative(e.path(), run).string(), bytes);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// A helper producer (features_stage.cc: the workers after the first, beside the tracker) waits
// while the producers are half the feed (4 of 8) or more frames ahead of the tracker, and is released by the
// tracker's takes, or with false by a detached or failed feed.
TEST(FeaturesFeed, AHelperWaitsUntilTheProducersAreBehind) {
  stages::FeaturesFeed feed(8);
  std::atomic<int> next{6};  // the producers have taken frames 0..5
  std::atomic<int> released{-1};
  std::thread helper([&] { released = feed.WaitUntilBehind([&] { return next.load(); }) ? 1 : 0; });
  for (int i = 0; i < 3; ++i) feed.Put(i, stages::FeedFrame());
  feed.Take(0);
  feed.Take(1);  // 6 frames taken by producers, 2 by the tracker: 4 ahead, not behind
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(released.load(), -1);
  feed.Take(2);  // 3 ahead: behind
  helper.join();
  EXPECT_EQ(released.load(), 1);

  for (bool fail : {false, true}) {
    stages::FeaturesFeed stopped(8);
    std::atomic<int> result{-1};
    std::thread waiting([&] { result = stopped.WaitUntilBehind([] { return 100; }) ? 1 : 0; });
    if (fail) {
      stopped.Fail(std::make_exception_ptr(std::runtime_error("producer failed")));
    } else {
      stopped.Detach();
    }
    waiting.join();
    EXPECT_EQ(result.load(), 0) << (fail ? "failed" : "detached");
  }
}

// A frame's keyframe inputs made beside the tracker (keyframe_inputs_ahead.h): taken in when
// they could be made; when loading the right image fails, nothing is thrown ahead and the frame's
// own loader is still there for a keyframe to meet the same error; a frame that never becomes a
// keyframe never waits; one preparation runs at a time; the right image's part made from its
// loaders alone, before the frame, is attached to that frame only.
TEST(KeyframeInputsAhead, TakenWhenMadeDroppedWhenFailedOneAtATime) {
  cv::Mat right(48, 64, CV_8UC1, cv::Scalar(9));
  frontend::StereoFrame good;
  good.index = 3;
  good.image[0] = cv::Mat(48, 64, CV_8UC1, cv::Scalar(5));
  good.load_right_image = [right] { return right; };
  frontend::StereoFrame bad = good;
  bad.index = 4;
  bad.load_right_image = []() -> cv::Mat { throw InputError("frame 4: right image unreadable"); };

  stages::KeyframeInputsAhead ahead(false, 1.0);
  EXPECT_FALSE(ahead.busy());
  frontend::StereoFrame prepared = good;
  EXPECT_FALSE(ahead.Attach(3, &prepared));  // nothing started
  ahead.Start(3, good);
  EXPECT_FALSE(ahead.Attach(2, &prepared));  // another frame's
  ASSERT_TRUE(ahead.Attach(3, &prepared));
  ASSERT_TRUE(prepared.take_keyframe_inputs);
  EXPECT_TRUE(prepared.image[1].empty());  // the tracker's frame is not written from the other thread
  stages::TakeKeyframeInputs(&prepared);
  EXPECT_FALSE(prepared.take_keyframe_inputs);
  EXPECT_EQ(prepared.index, 3);
  ASSERT_FALSE(prepared.image[1].empty());
  EXPECT_EQ(prepared.image[1].data, right.data);
  EXPECT_EQ(ahead.taken(), 1);

  ahead.Start(4, bad);
  frontend::StereoFrame given = bad;
  ASSERT_TRUE(ahead.Attach(4, &given));
  frontend::StereoFrame storage;
  EXPECT_THROW(frontend::WithRightImage(given, &storage), InputError);  // the keyframe's own load
  EXPECT_EQ(ahead.started(), 2);
  EXPECT_EQ(ahead.taken(), 1);

  // A preparation held up in loading: busy, and a second Start refused, until it ends.
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  frontend::StereoFrame slow = good;
  slow.load_right_image = [right, released] {
    released.wait();
    return right;
  };
  ahead.Start(5, slow);
  {
    frontend::StereoFrame not_a_keyframe = slow;
    ASSERT_TRUE(ahead.Attach(5, &not_a_keyframe));
  }  // dropped without waiting
  EXPECT_TRUE(ahead.busy());
  EXPECT_THROW(ahead.Start(6, good), std::exception);
  release.set_value();
  while (ahead.busy()) std::this_thread::yield();

  // The right image's loader alone, before the frame: the frame made later takes the image in.
  frontend::StereoFrame loaders;
  loaders.index = 7;
  loaders.load_right_image = good.load_right_image;
  ahead.Start(7, loaders);
  frontend::StereoFrame seventh = good;
  seventh.index = 7;
  ASSERT_TRUE(ahead.Attach(7, &seventh));
  frontend::StereoFrame taken_storage;
  const frontend::StereoFrame& keyframe = frontend::WithRightImage(seventh, &taken_storage);
  EXPECT_EQ(&keyframe, &taken_storage);
  EXPECT_EQ(keyframe.image[1].data, right.data);
  EXPECT_EQ(keyframe.image[0].data, good.image[0].data);  // the frame's own left image
  EXPECT_FALSE(keyframe.take_keyframe_inputs);
  EXPECT_EQ(ahead.started(), 4);
  EXPECT_EQ(ahead.taken(), 2);
}

TEST(RunPipelined, SameBytesAsSequentialAndOnlyMaxFrames) {
  synth::SynthConfig config = synth::PresetConfig("tiny");
  config.max_frames = 60;  // ~4 m with keyframes and local BA windows; ~20 s for the three runs
  const std::string data = testing::ScratchDir("run_pipelined_data");
  const synth::SynthSummary written = synth::WriteSynthDataset(config, data);
  RunInputs in;
  in.dataset_descriptor = written.descriptor_path;
  in.variant_path = std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam.json";
  in.max_frames = 40;  // of the 60 written: the features stage must stop there too

  const std::string seq = testing::ScratchDir("run_pipelined_sequential");
  const std::string two_dir = testing::ScratchDir("run_pipelined_two");
  const std::string three_dir = testing::ScratchDir("run_pipelined_three");
  in.threads = 1;
  in.out_dir = seq;
  const Json sequential = RunPipeline(in);
  in.threads = 2;
  in.out_dir = two_dir;
  const Json two = RunPipeline(in);
  in.threads = 3;  // more workers than cores: still the same bytes
  in.out_dir = three_dir;
  RunPipeline(in);

  for (const char* dir : {"features", "keyframes", "local_ba"}) {
    const auto reference = Files(seq, dir);
    ASSERT_FALSE(reference.empty()) << dir;
    EXPECT_EQ(Files(two_dir, dir), reference) << dir;
    EXPECT_EQ(Files(three_dir, dir), reference) << dir;
  }
  EXPECT_EQ(two["ate"]["rmse"], sequential["ate"]["rmse"]);
  const Json run = ReadJsonFile(two_dir + "/run.json");
  EXPECT_EQ(run["stages"]["features"], "done (beside the track stage)");

  // --max-frames 40: 40 frame files, no more, and a manifest that says so.
  int frame_files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(seq + "/features/frames")) ++frame_files;
  EXPECT_EQ(frame_files, 40);
  const Manifest features = ReadManifest(seq + "/features", "features", stages::kFeaturesManifestVersion);
  EXPECT_EQ(features.counts.at("frames"), 40);

  // A second run skips both stages, also on the pipelined path.
  const Json again = RunPipeline(in);
  const Json status = ReadJsonFile(in.out_dir + "/run.json");
  EXPECT_EQ(status["stages"]["features"], "skipped (manifest matches)");
  EXPECT_EQ(status["stages"]["track"], "skipped (manifest matches)");
  EXPECT_EQ(again["ate"]["rmse"], sequential["ate"]["rmse"]);

  // Features deleted, track up to date: the features stage recomputes beside a skipped
  // track stage (the feed is detached, nothing waits) and writes the same files.
  fs::remove_all(in.out_dir + "/features");
  RunPipeline(in);
  EXPECT_EQ(Files(in.out_dir, "features"), Files(seq, "features"));
  EXPECT_EQ(ReadJsonFile(in.out_dir + "/run.json")["stages"]["track"], "skipped (manifest matches)");

  // A features folder lacking what the variant reads (no corner descriptors): the track stage
  // refuses it, naming the option.
  TrackStageInputs track;
  track.dataset_descriptor = written.descriptor_path;
  track.variant = LoadVariant(in.variant_path);
  track.run_dir = testing::ScratchDir("run_pipelined_lacking");
  track.max_frames = 10;
  stages::FeaturesStageOptions lacking;
  lacking.features = track.variant.features;
  lacking.features.corner_surf_scale = 0.0;
  lacking.max_frames = 10;
  stages::RunFeaturesStage(written.descriptor_path, track.run_dir, lacking);
  try {
    RunTrackStage(track);
    ADD_FAILURE() << "a features folder without corner descriptors was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("corner_surf_scale"), std::string::npos) << e.what();
  }
}

// A failure on the features side reaches the tracker as the features stage's own error and
// leaves no finished features/ folder (an unreadable image half-way).
TEST(RunPipelined, FeaturesFailureStopsTheRun) {
  synth::SynthConfig config = synth::PresetConfig("tiny");
  config.max_frames = 20;
  const std::string data = testing::ScratchDir("run_pipelined_bad_data");
  const synth::SynthSummary written = synth::WriteSynthDataset(config, data);
  std::vector<std::string> left;
  for (const auto& e : fs::recursive_directory_iterator(data))
    if (e.path().extension() == ".png" && e.path().filename().string().rfind("SVS_L", 0) == 0)
      left.push_back(e.path().string());
  std::sort(left.begin(), left.end());
  ASSERT_EQ(left.size(), 20u);
  const std::string victim = left[12];  // frames 0-11 are tracked before the workers meet it
  RunInputs in;
  in.dataset_descriptor = written.descriptor_path;
  in.variant_path = std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam.json";
  in.out_dir = testing::ScratchDir("run_pipelined_bad_run");
  in.threads = 2;
  std::ofstream(victim, std::ios::trunc) << "not a png";
  EXPECT_THROW(RunPipeline(in), InputError);
  EXPECT_FALSE(fs::exists(in.out_dir + "/features/manifest.json"));
  EXPECT_FALSE(fs::exists(in.out_dir + "/local_ba/manifest.json"));
  EXPECT_EQ(ReadJsonFile(in.out_dir + "/run.json")["status"], "Failed");
}

// The track stage alone on cached features (`vismap track`; `vismap run` with features up to
// date) reads and decodes frames ahead on a thread of its own when it has more than one
// (features_prefetch.h): the bytes of the one-thread loop, and a bad features file is the same
// one error, with nothing written.
TEST(RunPipelined, TrackStagePrefetchGivesTheLoopsBytesAndErrors) {
  synth::SynthConfig config = synth::PresetConfig("tiny");
  config.max_frames = 30;
  const synth::SynthSummary written =
      synth::WriteSynthDataset(config, testing::ScratchDir("run_prefetch_data"));
  RunInputs in;
  in.dataset_descriptor = written.descriptor_path;
  in.variant_path = std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam.json";
  in.out_dir = testing::ScratchDir("run_prefetch_sequential");
  in.threads = 1;
  RunPipeline(in);
  const std::string sequential = in.out_dir;

  auto track = [&](const std::string& run, int threads) {
    TrackStageInputs t;
    t.dataset_descriptor = written.descriptor_path;
    t.variant = LoadVariant(in.variant_path);
    t.run_dir = run;
    t.force = true;
    t.threads = threads;
    return RunTrackStage(t);
  };
  const std::string ahead = testing::ScratchDir("run_prefetch_ahead");
  fs::copy(sequential + "/features", ahead + "/features", fs::copy_options::recursive);
  track(ahead, 2);
  for (const char* dir : {"keyframes", "local_ba"})
    EXPECT_EQ(Files(ahead, dir), Files(sequential, dir)) << dir;

  const std::string bad = testing::ScratchDir("run_prefetch_bad");
  fs::copy(sequential + "/features", bad + "/features", fs::copy_options::recursive);
  std::ofstream(bad + "/features/frames/000017.bin", std::ios::trunc) << "not a features file";
  std::string one_thread, two_threads;
  try {
    track(bad, 1);
  } catch (const InputError& e) {
    one_thread = e.what();
  }
  try {
    track(bad, 2);
  } catch (const InputError& e) {
    two_threads = e.what();
  }
  EXPECT_NE(one_thread.find("000017.bin"), std::string::npos) << one_thread;
  EXPECT_EQ(two_threads, one_thread);
  EXPECT_FALSE(fs::exists(bad + "/local_ba/manifest.json"));
  EXPECT_FALSE(fs::exists(bad + "/keyframes/manifest.json"));
}

}  // namespace
}  // namespace vismap
