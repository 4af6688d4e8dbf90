#include "pipeline/features/patch.h"

#include <gtest/gtest.h>

#include "pipeline/features/test_images.h"

namespace vismap::features {
namespace {

TEST(Patch, ZmssdMatchesHandValueAndIgnoresBrightnessOffset) {
  // 2x2 patches: a = (1 2 3 4), mean 2.5; b = (2 2 2 6), mean 3.
  // (a - 2.5) - (b - 3) = (-0.5, 0.5, 1.5, -1.5): ZMSSD = 0.25 + 0.25 + 2.25 + 2.25 = 5.
  Patch a, b;
  a.size = b.size = 2;
  a.values = {1, 2, 3, 4};
  a.mean = 2.5f;
  b.values = {2, 2, 2, 6};
  b.mean = 3.f;
  EXPECT_FLOAT_EQ(Zmssd(a, b), 5.f);
  Patch brighter = b;
  for (float& v : brighter.values) v += 40.f;
  brighter.mean += 40.f;
  EXPECT_FLOAT_EQ(Zmssd(a, brighter), 5.f);
}

TEST(Patch, ImageSearchFindsTheTrueOffsetUnderABrightnessChange) {
  const cv::Mat image = TexturedTestImage(120, 100, 5);
  Patch templ;
  ASSERT_TRUE(ExtractPatch(image, 60, 50, 8, &templ));
  EXPECT_FLOAT_EQ(ZmssdAt(image, templ, 60, 50), 0.f);
  // Shift the image by (+3, -2) and add 30 grey levels: the search must land on (63, 48)
  // with ZMSSD zero (saturation aside: the texture stays below 225).
  cv::Mat moved(image.size(), CV_8U, cv::Scalar(0));
  cv::Mat shifted = image * 0.85;  // keep headroom for the offset
  cv::Mat bright;
  shifted.convertTo(bright, CV_8U, 1.0, 30.0);
  bright(cv::Rect(0, 2, 117, 98)).copyTo(moved(cv::Rect(3, 0, 117, 98)));
  Patch scaled_templ;
  ASSERT_TRUE(ExtractPatch(shifted, 60, 50, 8, &scaled_templ));
  PatchSearchOptions opt;
  opt.radius = 6;
  const PatchMatch m = SearchPatch(moved, scaled_templ, 61.0, 49.0, opt);
  ASSERT_TRUE(m.found);
  EXPECT_EQ(m.x, 63);
  EXPECT_EQ(m.y, 48);
  EXPECT_LT(m.zmssd, 64 * 1.0f);  // rounding of the 8-bit conversion only
  // Restricted to candidates that exclude the truth, the best is worse.
  const std::vector<cv::Point> candidates = {{60, 50}, {58, 47}};
  const PatchMatch c = SearchPatch(moved, scaled_templ, 61.0, 49.0, opt, &candidates);
  EXPECT_GT(c.zmssd, m.zmssd);
}

TEST(Patch, BordersAndBadInputAreRejectedWithoutReading) {
  const cv::Mat image = TexturedTestImage(40, 30, 1);
  Patch p;
  EXPECT_FALSE(ExtractPatch(image, 3, 15, 8, &p));   // x - 4 < 0
  EXPECT_FALSE(ExtractPatch(image, 37, 15, 8, &p));  // [33, 41) leaves the 40-wide image
  EXPECT_TRUE(ExtractPatch(image, 36, 26, 8, &p));   // [32, 40) x [22, 30) just fits
  EXPECT_FALSE(ExtractPatch(cv::Mat(), 5, 5, 8, &p));
  EXPECT_FALSE(ExtractPatch(cv::Mat(30, 30, CV_32F), 15, 15, 8, &p));
  EXPECT_TRUE(p.empty());
  Patch q;
  ASSERT_TRUE(ExtractPatch(image, 20, 15, 8, &q));
  EXPECT_TRUE(std::isinf(ZmssdAt(image, q, 1, 1)));
  const PatchMatch none = SearchPatch(image, q, 500.0, 500.0, PatchSearchOptions());
  EXPECT_FALSE(none.found);
}

}  // namespace
}  // namespace vismap::features
