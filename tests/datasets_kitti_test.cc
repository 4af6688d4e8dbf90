// The KITTI reader on the real 51-frame slice of sequence 01, through the committed descriptor.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "datasets/dataset.h"
#include "pipeline/core/errors.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

const std::string kDescriptor = std::string(VISMAP_SOURCE_DIR) + "/datasets/descriptors/kitti_01_slice.json";

TEST(KittiReader, SliceLoadsWithBaselineAndPoses) {
  VISMAP_REAL_DATA(root, "kitti/sequences/01_frames_000000-000050");
  setenv("VISMAP_DATA", ::vismap::testing::RealDataRoot().c_str(), 1);
  const auto dataset = OpenDataset(kDescriptor);
  const StereoCalibration& c = dataset->calibration();
  EXPECT_EQ(dataset->name(), "kitti_01_slice");
  ASSERT_EQ(dataset->frames().size(), 51u);
  EXPECT_TRUE(c.rectified);
  EXPECT_EQ(c.left.width, 1241);
  EXPECT_EQ(c.left.height, 376);
  EXPECT_NEAR(c.left.fx, 718.856, 1e-6);
  // KITTI P1(0,3) = -fx * b: 386.1448 / 718.856 = 0.53716 m, the right camera at +x.
  EXPECT_NEAR(c.right_from_left.translation.x(), -0.537166, 1e-5);
  EXPECT_NEAR(c.right_from_left.translation.norm(), 0.537166, 1e-5);
  EXPECT_FALSE(c.left.HasDistortion());
  // No times.txt: index / 10 Hz.
  EXPECT_DOUBLE_EQ(dataset->frames()[10].timestamp, 1.0);
  EXPECT_EQ(dataset->ground_truth_format(), "kitti");
  EXPECT_EQ(dataset->ground_truth_rate_hz(), 10.0);
  EXPECT_TRUE(dataset->ground_truth_times_path().empty());
  std::ifstream poses(dataset->ground_truth_path());
  int lines = 0;
  for (std::string line; std::getline(poses, line);) lines += !line.empty();
  EXPECT_EQ(lines, 51);
  EXPECT_TRUE(dataset->odometry().empty());
  EXPECT_EQ(dataset->report().paired, 51);
  EXPECT_EQ(dataset->report().unpaired_left + dataset->report().unpaired_right, 0);

  cv::Mat left, right;
  dataset->LoadFrame(50, &left, &right);
  EXPECT_EQ(left.cols, 1241);
  EXPECT_EQ(right.rows, 376);
  EXPECT_EQ(left.type(), CV_8UC1);
}

TEST(KittiReader, NamedSegmentSelectsFrameRange) {
  VISMAP_REAL_DATA(root, "kitti/sequences/01_frames_000000-000050");
  setenv("VISMAP_DATA", ::vismap::testing::RealDataRoot().c_str(), 1);
  const auto dataset = OpenDataset(kDescriptor, "first_half");
  ASSERT_EQ(dataset->frames().size(), 26u);
  EXPECT_EQ(dataset->segment(), "first_half");
  EXPECT_EQ(dataset->frames().back().index, 25);
  EXPECT_THROW(OpenDataset(kDescriptor, "no_such_segment"), InputError);
}

// A two-frame KITTI sequence made here, broken one way at a time.
std::string KittiError(const std::string& name, const std::string& calib, const std::string& times,
                       const std::string& poses) {
  const std::string dir = ::vismap::testing::ScratchDir(name);
  for (const char* cam : {"image_0", "image_1"}) {
    std::filesystem::create_directories(dir + "/" + cam);
    for (const char* frame : {"000000.png", "000001.png"})
      cv::imwrite(dir + "/" + cam + "/" + frame, cv::Mat(10, 20, CV_8UC1, cv::Scalar(7)));
  }
  std::ofstream(dir + "/calib.txt") << calib;
  if (!times.empty()) std::ofstream(dir + "/times.txt") << times;
  if (!poses.empty()) std::ofstream(dir + "/poses.txt") << poses;
  std::ofstream(dir + "/d.json") << R"({"reader": "kitti", "root": "."})";
  try {
    const auto dataset = OpenDataset(dir + "/d.json");
    return "opened " + std::to_string(dataset->frames().size()) + " frames";
  } catch (const InputError& e) {
    return e.what();
  }
}

TEST(KittiReader, BadInputNamesFileAndLine) {
  const std::string p0 = "P0: 100 0 10 0 0 100 5 0 0 0 1 0\n";
  const std::string p1 = "P1: 100 0 10 -50 0 100 5 0 0 0 1 0\n";
  const std::string pose = "1 0 0 0 0 1 0 0 0 0 1 0\n";
  EXPECT_EQ(KittiError("kitti_ok", p0 + p1, "0.0\n0.1\n", pose + pose), "opened 2 frames");
  EXPECT_NE(KittiError("kitti_no_p1", p0, "", "").find("calib.txt: missing P1"), std::string::npos);
  EXPECT_NE(
      KittiError("kitti_bad_calib", p0 + "P1: 100 0 x\n", "", "").find("calib.txt:2: not a number in P1"),
      std::string::npos)
      << KittiError("kitti_bad_calib", p0 + "P1: 100 0 x\n", "", "");
  EXPECT_NE(KittiError("kitti_times", p0 + p1, "0.1\n0.0\n", "")
                .find("times.txt:2: timestamps not strictly increasing"),
            std::string::npos);
  EXPECT_NE(KittiError("kitti_nan", p0 + p1, "", pose + "1 0 0 nan 0 1 0 0 0 0 1 0\n")
                .find("poses.txt:2: column 4 is not finite"),
            std::string::npos)
      << KittiError("kitti_nan", p0 + p1, "", pose + "1 0 0 nan 0 1 0 0 0 0 1 0\n");
  EXPECT_NE(KittiError("kitti_short", p0 + p1, "", pose).find("poses.txt: has 1 poses for 2 frames"),
            std::string::npos);
  EXPECT_NE(
      KittiError("kitti_flipped", p0 + "P1: 100 0 10 50 0 100 5 0 0 0 1 0\n", "", "").find("baseline <= 0"),
      std::string::npos);
}

}  // namespace
}  // namespace vismap
