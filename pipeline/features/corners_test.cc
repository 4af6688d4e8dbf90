#include "pipeline/features/corners.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <opencv2/imgproc.hpp>
#include <tuple>

#include "pipeline/core/errors.h"
#include "pipeline/features/harris_response.h"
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
    const std::vector<cv::Point2f> truth = {{40, 40},  {69, 40},  {40, 69},   {69, 69},
                                            {120, 80}, {159, 80}, {120, 119}, {159, 119}};
    for (const cv::Point2f& t : truth) {
      bool found = false;
      for (const Corner& c : corners) found |= std::hypot(c.x - t.x, c.y - t.y) <= 2.0;
      EXPECT_TRUE(found) << "corner at " << t
                         << (detector == CornerDetector::kFast ? " (FAST)" : " (Harris)");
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

// The Harris response as it was computed before the fused pass: float products of central
// differences, three cv::boxFilter sums (zero border), then det - k trace^2 per pixel.
cv::Mat ReferenceHarris(const cv::Mat& image, int block, double k) {
  const int w = image.cols, h = image.rows;
  cv::Mat xx(h, w, CV_32F, cv::Scalar(0)), yy(h, w, CV_32F, cv::Scalar(0)), xy(h, w, CV_32F, cv::Scalar(0));
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const float gx = static_cast<float>(image.at<uint8_t>(y, x + 1) - image.at<uint8_t>(y, x - 1));
      const float gy = static_cast<float>(image.at<uint8_t>(y + 1, x) - image.at<uint8_t>(y - 1, x));
      xx.at<float>(y, x) = gx * gx;
      yy.at<float>(y, x) = gy * gy;
      xy.at<float>(y, x) = gx * gy;
    }
  const cv::Size window(block, block);
  for (cv::Mat* m : {&xx, &yy, &xy})
    cv::boxFilter(*m, *m, CV_32F, window, cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::Mat response(h, w, CV_32F);
  const float kf = static_cast<float>(k);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float a = xx.at<float>(y, x), b = yy.at<float>(y, x), c = xy.at<float>(y, x);
      response.at<float>(y, x) = a * b - c * c - kf * (a + b) * (a + b);
    }
  return response;
}

TEST(Corners, FusedHarrisResponseEqualsBoxFiltersBitForBit) {
  // Textures, a hard black/white checkerboard (largest products: 255^2 per pixel) and sizes
  // smaller than the window.
  cv::Mat checker(61, 47, CV_8U);
  for (int y = 0; y < checker.rows; ++y)
    for (int x = 0; x < checker.cols; ++x) checker.at<uint8_t>(y, x) = ((x / 2 + y / 2) % 2) ? 255 : 0;
  const std::vector<cv::Mat> images = {TexturedTestImage(640, 480, 42), TexturedTestImage(123, 77, 5),
                                       checker, TexturedTestImage(20, 20, 3)(cv::Rect(0, 0, 4, 3)).clone(),
                                       cv::Mat(1, 9, CV_8U, cv::Scalar(200))};
  for (const cv::Mat& image : images)
    for (int block : {2, 3, 4, 5, 8, 15}) {
      float max_response = -1.f;
      const cv::Mat fused = HarrisResponse(image, block, 0.04, &max_response).clone();
      const cv::Mat reference = ReferenceHarris(image, block, 0.04);
      ASSERT_EQ(fused.size(), reference.size());
      int differing = 0;
      for (int y = 0; y < image.rows; ++y)
        for (int x = 0; x < image.cols; ++x)
          differing += std::memcmp(&fused.at<float>(y, x), &reference.at<float>(y, x), sizeof(float)) != 0;
      EXPECT_EQ(differing, 0) << image.size() << " block " << block;
      double reference_max = 0.0;
      cv::minMaxLoc(reference, nullptr, &reference_max);
      EXPECT_EQ(max_response, static_cast<float>(std::max(0.0, reference_max)))
          << image.size() << " block " << block;
    }
}

// The grid keeps, per cell, the strongest max_per_cell of all candidates (ties by row, then
// column), in cell order: compare against the unlimited output filtered by hand.
TEST(Corners, GridKeepsTheStrongestPerCellInCellOrder) {
  for (CornerDetector detector : {CornerDetector::kFast, CornerDetector::kHarris}) {
    CornerOptions all;
    all.detector = detector;
    all.pyramid_levels = 2;
    all.max_per_cell = 100000;
    CornerOptions few = all;
    few.max_per_cell = 3;
    const cv::Mat image = TexturedTestImage(250, 190, 11);
    const std::vector<Corner> every = DetectCorners(image, all);
    const std::vector<Corner> kept = DetectCorners(image, few);
    // Expected: group by (level, cell row, cell column), order by score desc, y, x; keep 3.
    std::map<std::tuple<int, int, int>, std::vector<Corner>> cells;
    for (const Corner& c : every)
      cells[{c.level, c.level_y / all.grid_cell, c.level_x / all.grid_cell}].push_back(c);
    std::vector<Corner> expected;
    for (auto& [key, list] : cells) {
      std::sort(list.begin(), list.end(), [](const Corner& a, const Corner& b) {
        if (a.score != b.score) return a.score > b.score;
        return a.level_y != b.level_y ? a.level_y < b.level_y : a.level_x < b.level_x;
      });
      for (size_t i = 0; i < std::min<size_t>(3, list.size()); ++i) expected.push_back(list[i]);
    }
    ASSERT_GT(every.size(), kept.size() + 100);
    ASSERT_EQ(kept.size(), expected.size());
    for (size_t i = 0; i < kept.size(); ++i) {
      EXPECT_EQ(kept[i].level, expected[i].level) << i;
      EXPECT_EQ(kept[i].level_x, expected[i].level_x) << i;
      EXPECT_EQ(kept[i].level_y, expected[i].level_y) << i;
      EXPECT_EQ(kept[i].score, expected[i].score) << i;
    }
  }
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
