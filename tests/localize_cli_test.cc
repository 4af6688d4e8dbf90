// `vismap localize --run RUN --left IMG [--right IMG]` end to end on a map of the `tiny` preset:
// a stereo pair the map saw is localized at its true pose and the right image confirms it; a
// right image of another place is rejected by the stereo check; an image without features is
// "not localized" (exit 1); bad input is one line, exit 2.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "datasets/dataset.h"
#include "datasets/synth/synth.h"
#include "evaluation/trajectory_io.h"
#include "pipeline/stages/track_stage.h"
#include "pipeline/stages/variant.h"
#include "tests/cli_util.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

using testing::CountLines;
using testing::RunVismap;

constexpr int kMapFrames = 50;

struct Fixture {
  std::string run_dir;
  std::unique_ptr<StereoDataset> dataset;
  Trajectory truth;  // true left-camera poses (synth world)
};

// The tiny preset's first 70 frames rendered, the first kMapFrames tracked with surf_ptam.json.
const Fixture& Map() {
  static const Fixture* fixture = [] {
    auto* f = new Fixture;
    synth::SynthConfig config = synth::PresetConfig("tiny");
    config.max_frames = 70;
    const synth::SynthSummary data = synth::WriteSynthDataset(config, testing::ScratchDir("tiny"));
    TrackStageInputs in;
    in.dataset_descriptor = data.descriptor_path;
    in.variant = LoadVariant(std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam.json");
    in.run_dir = testing::ScratchDir("run");
    in.max_frames = kMapFrames;
    RunTrackStage(in);
    f->run_dir = in.run_dir;
    f->dataset = OpenDataset(data.descriptor_path);
    TrajectoryReadOptions tum;
    tum.format = "tum";
    f->truth = ReadTrajectory(f->dataset->extra_files().at("camera_poses_tum"), tum);
    return f;
  }();
  return *fixture;
}

std::string Localize(const std::string& left, const std::string& right = "", std::string run = "") {
  return "localize --run " + (run.empty() ? Map().run_dir : run) + " --left " + left +
         (right.empty() ? "" : " --right " + right) + " --variant " + VISMAP_SOURCE_DIR +
         "/pipeline/variants/surf_ptam_relocalization.json";
}

Rigid3d TruePose(int frame) {
  const double t = Map().dataset->frames()[frame].timestamp;
  for (const PoseSample& s : Map().truth.samples) {
    if (std::abs(s.t - t) < 1e-6) return Rigid3d(s.rotation, s.position);
  }
  ADD_FAILURE() << "no true pose for frame " << frame;
  return Rigid3d();
}

TEST(LocalizeCli, AStereoPairTheMapSawIsLocalizedAndConfirmedByTheRightImage) {
  const int frame = 45;  // between keyframes of the mapped stretch
  const StereoFrameInfo& info = Map().dataset->frames()[frame];
  const testing::CommandResult r = RunVismap(Localize(info.left_path, info.right_path));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("localized against keyframe"), std::string::npos) << r.out;
  int agreeing = 0, with_depth = 0;
  const size_t at = r.out.find("stereo check: ");
  ASSERT_NE(at, std::string::npos) << r.out;
  ASSERT_EQ(std::sscanf(r.out.c_str() + at, "stereo check: %d of %d", &agreeing, &with_depth), 2) << r.out;
  EXPECT_GE(agreeing, 10);
  EXPECT_GE(agreeing * 2, with_depth);
  // The pose against the truth: the tracker's world is frame 0's left camera.
  const size_t pose_at = r.out.find("qw): ");
  ASSERT_NE(pose_at, std::string::npos) << r.out;
  std::istringstream pose(r.out.substr(pose_at + 5));
  double tx, ty, tz, qx, qy, qz, qw;
  pose >> tx >> ty >> tz >> qx >> qy >> qz >> qw;
  const Rigid3d true_in_map = TruePose(0).Inverse() * TruePose(frame);
  const double error = (true_in_map.translation - Eigen::Vector3d(tx, ty, tz)).norm();
  std::printf("frame %d: %s -> position error %.4f m\n", frame, r.out.c_str(), error);
  EXPECT_LT(error, 0.05);
}

TEST(LocalizeCli, ARightImageOfAnotherPlaceIsRejected) {
  const StereoFrameInfo& left = Map().dataset->frames()[45];
  const StereoFrameInfo& other = Map().dataset->frames()[5];  // 2.8 m back
  const testing::CommandResult r = RunVismap(Localize(left.left_path, other.right_path));
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_EQ(r.out.find("not localized: the right image disagrees"), 0u) << r.out;
  EXPECT_EQ(CountLines(r.out), 1) << r.out;
}

TEST(LocalizeCli, AnImageWithoutFeaturesIsNotLocalized) {
  const std::string black = testing::ScratchDir("black") + "/black.png";
  const PinholeCamera& left = Map().dataset->calibration().left;
  ASSERT_TRUE(cv::imwrite(black, cv::Mat::zeros(left.height, left.width, CV_8UC1)));
  const testing::CommandResult r = RunVismap(Localize(black));
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_EQ(r.out, "not localized: the image has no features\n");
}

TEST(LocalizeCli, BadInputIsOneLine) {
  const StereoFrameInfo& info = Map().dataset->frames()[45];
  const std::string small = testing::ScratchDir("small") + "/small.png";
  ASSERT_TRUE(cv::imwrite(small, cv::Mat::zeros(240, 320, CV_8UC1)));
  const std::string missing = testing::ScratchDir("missing") + "/none.png";
  const std::string empty_run = testing::ScratchDir("empty_run");
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases = {
      {Localize(info.left_path, missing), "vismap: error: " + missing + ": no such image file\n"},
      {Localize(info.left_path, small),
       "vismap: error: " + small + ": 320x240 pixels, the map's right camera is 640x480\n"},
      {Localize(small), "vismap: error: " + small + ": 320x240 pixels, the map's left camera is 640x480\n"},
      {Localize(info.left_path, "", empty_run),
       "vismap: error: " + empty_run + "/local_ba/map.bin: no map (track the run first)\n"},
  };
  for (const Case& c : cases) {
    const testing::CommandResult r = RunVismap(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_EQ(r.err, c.expected) << c.args;
    EXPECT_EQ(r.out, "") << c.args;
  }
}

}  // namespace
}  // namespace vismap
