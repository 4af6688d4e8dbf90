// The planar evaluation's floor (issue 11): the synthetic presets' true left-camera poses
// (<prefix>-CAMERA_POSES.tum), evaluated through exactly the options `vismap run` builds
// (RunEvalOptions) against the robot-centre ground truth (-GT-extended.csv), must score ~0.
// The thesis's camera-centre comparison ("eval": {"frame": "camera"}) keeps the lever arm
// robot_from_left in the error; it is checked to stay what it was (the old floor), so the
// robot frame is shown to be what removes it.
//
// The presets are rendered at 64x48 without blur (the trajectory, the rig and the ground truth
// do not depend on the image size) over the frames `make demo` tracks: icg 550, bicocca 1,500.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "datasets/dataset.h"
#include "datasets/synth/synth.h"
#include "evaluation/eval_stage.h"
#include "pipeline/stages/run_eval_options.h"
#include "pipeline/stages/variant.h"
#include "tests/cli_util.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

struct Floor {
  double robot_rmse = 0, robot_max = 0, camera_rmse = 0, camera_mean = 0;
  std::string robot_frame, camera_frame;
};

Floor MeasureFloor(const std::string& preset, int frames, const std::string& variant_name) {
  synth::SynthConfig config = synth::PresetConfig(preset);
  config.seed = 1;
  config.max_frames = frames;
  config.width = 64;
  config.height = 48;
  config.motion_blur = false;
  const std::string dir = testing::ScratchDir(preset);
  synth::WriteSynthDataset(config, dir + "/data");
  const std::unique_ptr<StereoDataset> dataset = OpenDataset(dir + "/data/dataset.json");
  const std::string camera_poses = dataset->extra_files().at("camera_poses_tum");

  const Variant variant = LoadVariant(std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/" + variant_name);
  Floor floor;
  const Json robot = RunEval(camera_poses, dataset->ground_truth_path(),
                             RunEvalOptions(variant, *dataset, ""), dir + "/eval_robot");
  floor.robot_rmse = robot["ate"]["rmse"].get<double>();
  floor.robot_max = robot["ate"]["max"].get<double>();
  floor.robot_frame = robot["frame"].get<std::string>();

  // The thesis's comparison, named in a variant's "eval" object.
  const std::string camera_variant = dir + "/camera_variant.json";
  std::ofstream(camera_variant) << R"({"name": "camera", "eval": {"frame": "camera"}})";
  const Json camera =
      RunEval(camera_poses, dataset->ground_truth_path(),
              RunEvalOptions(LoadVariant(camera_variant), *dataset, ""), dir + "/eval_camera");
  floor.camera_rmse = camera["ate"]["rmse"].get<double>();
  floor.camera_mean = camera["ate"]["mean"].get<double>();
  std::printf("%s %d frames: robot frame ATE rmse %.6f max %.6f m; camera frame ATE mean %.4f rmse %.4f m\n",
              preset.c_str(), frames, floor.robot_rmse, floor.robot_max, floor.camera_mean,
              floor.camera_rmse);
  floor.camera_frame = camera["frame"].get<std::string>();
  std::filesystem::remove_all(dir);
  return floor;
}

// Measured (docs/evaluation.md): robot frame ATE RMSE tiny 0.34 mm, icg 550 frames 0.26 mm,
// bicocca 1,500 frames 0.04 mm (what remains is the linear interpolation of the 7.5 / 15 Hz
// camera poses at the 5 Hz ground-truth times on turns); the camera frame keeps the lever arm,
// mean 0.0585 / 0.0399 / 0.0707 m (issue 11's figures for icg and bicocca).
TEST(EvalSynthFloor, TinyTrueCameraPosesScoreBelowOneMillimetre) {
  const Floor f = MeasureFloor("tiny", 0, "surf_ptam.json");
  EXPECT_EQ(f.robot_frame, "robot");
  EXPECT_LT(f.robot_rmse, 1e-3);
  EXPECT_EQ(f.camera_frame, "camera");
  EXPECT_GT(f.camera_mean, 0.05);
}

// `vismap eval` takes the extrinsic from a descriptor (--dataset) or as numbers
// (--robot-from-est), and --frame camera keeps the thesis's comparison.
TEST(EvalSynthFloor, EvalCommandTakesTheExtrinsic) {
  synth::SynthConfig config = synth::PresetConfig("tiny");
  config.seed = 1;
  config.width = 64;
  config.height = 48;
  config.motion_blur = false;
  const std::string dir = testing::ScratchDir("cli");
  synth::WriteSynthDataset(config, dir + "/data");
  const std::unique_ptr<StereoDataset> dataset = OpenDataset(dir + "/data/dataset.json");
  const std::string est = "--est " + dataset->extra_files().at("camera_poses_tum") + " --plane-fit";
  const std::string gt = " --gt " + dataset->ground_truth_path();
  auto rmse = [&](const std::string& args, const std::string& out) {
    const testing::CommandResult r = testing::RunVismap("-q eval " + args + " --out " + dir + "/" + out);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const Json m = ReadJsonFile(dir + "/" + out + "/metrics.json");
    return std::make_pair(m["frame"].get<std::string>(), m["ate"]["rmse"].get<double>());
  };
  // --dataset: the descriptor's robot_from_left and its ground truth.
  const auto by_descriptor = rmse(est + " --dataset " + dir + "/data/dataset.json", "descriptor");
  EXPECT_EQ(by_descriptor.first, "robot");
  EXPECT_LT(by_descriptor.second, 1e-3);
  // The same extrinsic as numbers (robot_from_left of the tiny preset: t, q xyzw).
  const Rigid3d& e = dataset->calibration().robot_from_left;
  char numbers[256];
  std::snprintf(numbers, sizeof(numbers), " --robot-from-est %.9f %.9f %.9f %.9f %.9f %.9f %.9f",
                e.translation.x(), e.translation.y(), e.translation.z(), e.rotation.x(), e.rotation.y(),
                e.rotation.z(), e.rotation.w());
  const auto by_numbers = rmse(est + gt + numbers, "numbers");
  EXPECT_EQ(by_numbers.first, "robot");
  EXPECT_NEAR(by_numbers.second, by_descriptor.second, 1e-6);
  // No extrinsic, or --frame camera: the camera centre (the lever arm stays in the error).
  const auto plain = rmse(est + gt, "plain");
  EXPECT_EQ(plain.first, "camera");
  EXPECT_GT(plain.second, 0.05);
  const auto camera = rmse(est + " --dataset " + dir + "/data/dataset.json --frame camera", "camera");
  EXPECT_EQ(camera.first, "camera");
  EXPECT_DOUBLE_EQ(camera.second, plain.second);
  // --frame robot without an extrinsic, a bad quaternion: one line, exit 2.
  for (const std::string& bad : {est + gt + " --frame robot", est + gt + " --robot-from-est 0 0 0 0 0 0 2"}) {
    const testing::CommandResult r = testing::RunVismap("eval " + bad + " --out " + dir + "/bad");
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_EQ(testing::CountLines(r.err), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/bad"));
  }
  std::filesystem::remove_all(dir);
}

TEST(EvalSynthFloor, IcgDemoFramesScoreBelowOneMillimetre) {
  const Floor f = MeasureFloor("icg", 550, "stereo_ptam.json");
  EXPECT_LT(f.robot_rmse, 1e-3);
  EXPECT_NEAR(f.camera_mean, 0.0399, 0.001);  // the mean issue 11 measured on make demo's icg
}

TEST(EvalSynthFloor, BicoccaDemoFramesScoreBelowOneMillimetre) {
  const Floor f = MeasureFloor("bicocca", 1500, "surf_ptam.json");
  EXPECT_LT(f.robot_rmse, 1e-3);
  EXPECT_NEAR(f.camera_mean, 0.0707, 0.001);  // the mean issue 11 measured on make demo's bicocca
}

}  // namespace
}  // namespace vismap
