// The KITTI reader on the real 51-frame slice of sequence 01, through the committed descriptor.
#include <fstream>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace vismap
