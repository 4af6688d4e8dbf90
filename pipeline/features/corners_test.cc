#include "pipeline/features/corners.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "pipeline/core/errors.h"
#include "pipeline/features/test_images.h"

namespace vismap::features {
namespace {

// Bright squares on dark, slightly blurred (ideal step corners make plateaus of equal FAST
// score that non-maximum suppression removes entirely): four corners each at known pixels.
cv::Mat Squares() {
  cv::Mat image(160, 200, CV_8U, cv::Scalar(20));
  cv::rectangle(image, cv::Rect(40, 40, 30, 30), cv::Scalar(230), cv::FILLED);
  cv::rectangle(image, cv::Rect(120, 80, 40, 40), cv::Scalar(230), cv::FILLED);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  return image;
}

TEST(Corners, FastAndHarrisFindTheSquareCorners) {
  for (CornerDetector detector : {CornerDetector::kFast, CornerDetector::kHarris}) {
    CornerOptions opt;
    opt.detector = detector;
    opt.pyramid_levels = 1;
    const std::vector<Corner> corners = DetectCorners(Squares(), opt);
    const std::vector<cv::Point2f> truth = {{40, 40}, {69, 40}, {40, 69}, {69, 69},
                                            {120, 80}, {159, 80}, {120, 119}, {159, 119}};
    for (const cv::Point2f& t : truth) {
      bool found = false;
      for (const Corner& c : corners) found |= std::hypot(c.x - t.x, c.y - t.y) <= 2.0;
      EXPECT_TRUE(found) << "corner at " << t << (detector == CornerDetector::kFast ? " (FAST)" : " (Harris)");
    }
    // Nothing far from the squares' corners.
    for (const Corner& c : corners) {
      float nearest = 1e9f;
      for (const cv::Point2f& t : truth) nearest = std::min(nearest, std::hypot(c.x - t.x, c.y - t.y));
      EXPECT_LE(nearest, 3.f) << c.x << ", " << c.y;
    }
  }
}

TEST(Corners, PyramidCoordinatesMapToLevelZeroAndGridLimitsCount) {
  const cv::Mat image = TexturedTestImage(320, 240, 9);
  CornerOptions opt;
  opt.max_per_cell = 2;
  const ImagePyramid pyramid = BuildPyramid(image, 4);
  ASSERT_EQ(pyramid.size(), 4);
  EXPECT_EQ(pyramid.levels[3].cols, 40);
  const std::vector<Corner> corners = DetectCorners(pyramid, opt);
  std::vector<int> per_level(4, 0);
  for (const Corner& c : corners) {
    ++per_level[c.level];
    const float scale = static_cast<float>(1 << c.level);
    EXPECT_FLOAT_EQ(c.x, (c.level_x + 0.5f) * scale - 0.5f);
    EXPECT_GE(c.level_x, opt.border);
  }
  // Level 0 has 10 x 8 cells of 32 px: at most 2 each.
  EXPECT_LE(per_level[0], 160);
  EXPECT_GT(per_level[0], 40);
  EXPECT_GT(per_level[2], 0);
  // Deterministic.
  const std::vector<Corner> again = DetectCorners(pyramid, opt);
  ASSERT_EQ(again.size(), corners.size());
  for (size_t i = 0; i < corners.size(); ++i) EXPECT_EQ(again[i].x, corners[i].x);
}

TEST(Corners, BadInputIsHandled) {
  CornerOptions opt;
  EXPECT_TRUE(DetectCorners(cv::Mat(), opt).empty());
  EXPECT_TRUE(DetectCorners(cv::Mat(6, 6, CV_8U, cv::Scalar(3)), opt).empty());
  EXPECT_TRUE(DetectCorners(cv::Mat(100, 100, CV_8U, cv::Scalar(3)), opt).empty());  // flat
  opt.detector = CornerDetector::kHarris;
  EXPECT_TRUE(DetectCorners(cv::Mat(100, 100, CV_8U, cv::Scalar(3)), opt).empty());
  EXPECT_THROW(DetectCorners(cv::Mat(50, 50, CV_8UC3), opt), InputError);
  opt.grid_cell = 0;
  EXPECT_THROW(DetectCorners(Squares(), opt), InputError);
}

}  // namespace
}  // namespace vismap::features
