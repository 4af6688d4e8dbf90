#include "pipeline/features/surf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "pipeline/core/errors.h"
#include "pipeline/features/test_images.h"

namespace vismap::features {
namespace {

cv::Mat TexturedImage(int width, int height, uint32_t seed) { return TexturedTestImage(width, height, seed); }

TEST(IntegralImage, BoxSumsMatchHandSums) {
  // 3x4 image with values 1..12 row by row.
  cv::Mat image(3, 4, CV_8U);
  for (int i = 0; i < 12; ++i) image.at<uint8_t>(i / 4, i % 4) = static_cast<uint8_t>(i + 1);
  const IntegralImage ii(image);
  EXPECT_EQ(ii.BoxSum(0, 0, 4, 3), 78.f);               // 1 + ... + 12
  EXPECT_EQ(ii.BoxSum(1, 1, 2, 2), 6.f + 7 + 10 + 11);  // the inner 2x2
  EXPECT_EQ(ii.BoxSum(3, 0, 1, 3), 4.f + 8 + 12);       // last column
  EXPECT_EQ(ii.BoxSum(2, 2, 0, 1), 0.f);                // empty box
  EXPECT_TRUE(ii.BoxInside(0, 0, 4, 3));
  EXPECT_FALSE(ii.BoxInside(1, 0, 4, 3));
}

TEST(IntegralImage, LargeImageSumsStayExact) {
  // 5000 x 4000 x 255 = 5.1e9 > 2^32: the table wraps, box sums must not.
  cv::Mat image(4000, 5000, CV_8U, cv::Scalar(255));
  const IntegralImage ii(image);
  EXPECT_EQ(ii.BoxSum(4000, 3000, 100, 100), 255.f * 100 * 100);
  EXPECT_EQ(ii.BoxSum(4900, 3990, 100, 10), 255.f * 1000);
}

// A reused table (Reset without a fill) equals a fresh one, whatever it held before: larger,
// smaller or the same size, bright or dark.
TEST(IntegralImage, ResetReusesTheTableAndEqualsAFreshOne) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> grey(0, 255);
  IntegralImage reused;
  for (const cv::Size size : {cv::Size(40, 30), cv::Size(64, 48), cv::Size(17, 9), cv::Size(64, 48)}) {
    cv::Mat image(size, CV_8U);
    for (int y = 0; y < image.rows; ++y)
      for (int x = 0; x < image.cols; ++x) image.at<uint8_t>(y, x) = static_cast<uint8_t>(grey(rng));
    reused.Reset(cv::Mat(64, 48, CV_8U, cv::Scalar(255)));  // stale contents of another size
    reused.Reset(image);
    const IntegralImage fresh(image);
    ASSERT_EQ(reused.stride(), fresh.stride());
    ASSERT_EQ(reused.height(), fresh.height());
    for (size_t i = 0; i < static_cast<size_t>(fresh.stride()) * (fresh.height() + 1); ++i)
      ASSERT_EQ(reused.data()[i], fresh.data()[i]) << size << " element " << i;
    EXPECT_EQ(reused.BoxSum(0, 0, size.width, 1), cv::sum(image.row(0))[0]);
  }
}

TEST(IntegralImage, RejectsWrongType) {
  cv::Mat colour(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_THROW(IntegralImage{colour}, InputError);
  cv::Mat floats(10, 10, CV_32F, cv::Scalar(1));
  EXPECT_THROW(IntegralImage{floats}, InputError);
  EXPECT_TRUE(IntegralImage(cv::Mat()).empty());
}

TEST(SurfFilters, SizesAreOpenCVs) {
  // (9 + 6 l) 2^o: each octave doubles the first octave's sizes (not the papers' 15, 27, ...).
  EXPECT_EQ(SurfFilterSize(0, 0), 9);
  EXPECT_EQ(SurfFilterSize(0, 3), 27);
  EXPECT_EQ(SurfFilterSize(1, 0), 18);
  EXPECT_EQ(SurfFilterSize(1, 3), 54);
  EXPECT_EQ(SurfFilterSize(2, 1), 60);
  EXPECT_EQ(SurfFilterSize(3, 3), 216);
}

TEST(SurfFilters, PapersGeometryIsTheTableOfBayEtAl) {
  // 3 (2^(o+1) (l+1) + 1): 9, 15, 21, 27 | 15, 27, 39, 51 | 27, 51, 75, 99 | 51, 99, 147, 195.
  const SurfGeometry p = SurfGeometry::kPapers;
  EXPECT_EQ(SurfFilterSize(0, 0, p), 9);
  EXPECT_EQ(SurfFilterSize(0, 3, p), 27);
  EXPECT_EQ(SurfFilterSize(1, 0, p), 15);
  EXPECT_EQ(SurfFilterSize(1, 3, p), 51);
  EXPECT_EQ(SurfFilterSize(2, 1, p), 51);
  EXPECT_EQ(SurfFilterSize(3, 3, p), 195);
  // Centre h = (L - 1) / 2, lobe l = L / 3: band [h - l + 1, h + l) (2 l - 1 wide), Dxy lobes
  // [h - l, h) and mirrored; by hand at L = 9 (h 4, l 3), 21 (10, 7), 27 (13, 9).
  const int expected[3][5] = {{9, 2, 7, 1, 4}, {21, 4, 17, 3, 10}, {27, 5, 22, 4, 13}};
  for (const auto& e : expected) {
    const BoxFilterLobes lobes = SurfFilterLobes(e[0], p);
    EXPECT_EQ(lobes.band_begin, e[1]) << e[0];
    EXPECT_EQ(lobes.band_end, e[2]) << e[0];
    EXPECT_EQ(lobes.mixed_begin, e[3]) << e[0];
    EXPECT_EQ(lobes.mixed_end, e[4]) << e[0];
    EXPECT_FLOAT_EQ(lobes.inv_second_area, 1.f / (e[0] * e[0])) << e[0];  // whole filter
    EXPECT_FLOAT_EQ(lobes.inv_mixed_area, 1.f / (e[0] * e[0])) << e[0];
  }
  EXPECT_THROW(SurfFilterLobes(18, p), std::logic_error);  // even: no centre pixel
  // The 9x9 filter's middle pixel (90) with the whole-filter normalization: -2 * 90 / 81.
  cv::Mat image(21, 21, CV_8U, cv::Scalar(0));
  image.at<uint8_t>(10, 10) = 90;
  const HessianResponse h = BoxHessianAt(IntegralImage(image), 6, 6, 9, p);
  EXPECT_FLOAT_EQ(h.dxx, -180.f / 81);
  EXPECT_FLOAT_EQ(h.dyy, -180.f / 81);
  EXPECT_FLOAT_EQ(h.dxy, 0.f);
}

TEST(SurfFilters, LobesAreThe9x9PatternScaledAndRounded) {
  // round(L v / 9) of the pattern's edges v = 2, 7 (band) and 1, 4 (Dxy lobe), by hand:
  // L = 15: 3.33, 11.67, 1.67, 6.67; L = 18: 4, 14, 2, 8; L = 21: 4.67, 16.33, 2.33, 9.33.
  const int expected[4][5] = {{9, 2, 7, 1, 4}, {15, 3, 12, 2, 7}, {18, 4, 14, 2, 8}, {21, 5, 16, 2, 9}};
  for (const auto& e : expected) {
    const BoxFilterLobes lobes = SurfFilterLobes(e[0]);
    EXPECT_EQ(lobes.band_begin, e[1]) << e[0];
    EXPECT_EQ(lobes.band_end, e[2]) << e[0];
    EXPECT_EQ(lobes.mixed_begin, e[3]) << e[0];
    EXPECT_EQ(lobes.mixed_end, e[4]) << e[0];
  }
  // The papers' geometry would have a 2 * 7 - 1 = 13 pixel band at L = 21, not 11.
  EXPECT_FLOAT_EQ(SurfFilterLobes(21).inv_second_area, 1.f / (7 * 11));
  EXPECT_FLOAT_EQ(SurfFilterLobes(21).inv_mixed_area, 1.f / (7 * 7));
}

TEST(SurfFilters, BoxHessianMatchesHandComputedValues) {
  // A single bright pixel (value 90) at the centre of a 9x9 filter whose top-left pixel is
  // (6, 6): Dyy and Dxx see it in their middle lobe (weight -2, lobe area 3 x 5 = 15), Dxy in
  // none of its lobes.
  cv::Mat image(21, 21, CV_8U, cv::Scalar(0));
  image.at<uint8_t>(10, 10) = 90;
  const IntegralImage ii(image);
  HessianResponse h = BoxHessianAt(ii, 6, 6, 9);
  EXPECT_FLOAT_EQ(h.dxx, -2.f * 90 / 15);
  EXPECT_FLOAT_EQ(h.dyy, -2.f * 90 / 15);
  EXPECT_FLOAT_EQ(h.dxy, 0.f);
  EXPECT_FLOAT_EQ(h.det(), 12.f * 12.f);
  // The pixel at (x - 2, y - 2) = filter pixel (2, 2) lies in the Dxy top-left lobe ([1, 4)^2,
  // weight +1, area 9), in Dxx's left lobe (columns [0, 3), rows [2, 7)) and Dyy's top lobe.
  image.at<uint8_t>(10, 10) = 0;
  image.at<uint8_t>(8, 8) = 45;
  const IntegralImage ii2(image);
  h = BoxHessianAt(ii2, 6, 6, 9);
  EXPECT_FLOAT_EQ(h.dxy, 5.f);  // 45 / 9
  EXPECT_FLOAT_EQ(h.dxx, 3.f);  // 45 / 15
  EXPECT_FLOAT_EQ(h.dyy, 3.f);
  // Filter row 1 (outside Dxx's band [2, 7)), column 3: Dyy's top lobe, Dxy's top-left lobe.
  image.at<uint8_t>(8, 8) = 0;
  image.at<uint8_t>(7, 9) = 45;
  const IntegralImage ii3(image);
  h = BoxHessianAt(ii3, 6, 6, 9);
  EXPECT_FLOAT_EQ(h.dxx, 0.f);
  EXPECT_FLOAT_EQ(h.dyy, 3.f);
  EXPECT_FLOAT_EQ(h.dxy, 5.f);
  EXPECT_THROW(BoxHessianAt(ii3, 13, 6, 9), std::logic_error);  // leaves the image
}

TEST(SurfFilters, EachLobeIsDividedByItsOwnArea) {
  // L = 21 (top-left (0, 0)): thirds of 7, band [5, 16) (11 wide), Dxy lobes [2, 9) and
  // [12, 19). A bright square (100) on Dxx's middle lobe, columns [7, 14) x rows [5, 16):
  //   Dxx = -2 * 100 * 77 / 77 = -200;
  //   Dyy (columns [5, 16)): rows 5-6 in the top lobe (2 x 7 px), 7-13 in the middle (7 x 7),
  //       14-15 in the bottom (2 x 7): (1400 - 2 * 4900 + 1400) / 77 = -7000 / 77;
  //   Dxy: 2 x 4 pixels in each of the four lobes, + - - +: 0.
  // Plus one pixel of 49 at (2, 2): in Dxy's top-left lobe only (outside both bands):
  //   Dxy = 49 / 49 = 1. (Dividing by L^2 = 441 instead would give Dxx = -200 * 77 / 441.)
  cv::Mat image(21, 21, CV_8U, cv::Scalar(0));
  image(cv::Rect(7, 5, 7, 11)).setTo(100);
  image.at<uint8_t>(2, 2) = 49;
  const HessianResponse h = BoxHessianAt(IntegralImage(image), 0, 0, 21);
  EXPECT_FLOAT_EQ(h.dxx, -200.f);
  EXPECT_FLOAT_EQ(h.dyy, -7000.f / 77);
  EXPECT_FLOAT_EQ(h.dxy, 1.f);
  EXPECT_FLOAT_EQ(h.det(), 200.f * 7000.f / 77 - 0.81f);
}

TEST(SurfFilters, HaarOfARampIsItsSlopeTimesArea) {
  // I(x, y) = 3x + 2y: right half minus left half over a size-4 box is 3 * (2 * 4) * 2 = 48.
  cv::Mat image(20, 20, CV_8U);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) image.at<uint8_t>(y, x) = static_cast<uint8_t>(3 * x + 2 * y);
  const IntegralImage ii(image);
  float dx, dy;
  ASSERT_TRUE(HaarResponse(ii, 10, 10, 4, &dx, &dy));
  EXPECT_FLOAT_EQ(dx, 3.f * 2 * 8);  // each of the 8 pixels on the right is 2 columns further: 3*2
  EXPECT_FLOAT_EQ(dy, 2.f * 2 * 8);
  EXPECT_FALSE(HaarResponse(ii, 1, 10, 4, &dx, &dy));
  EXPECT_EQ(dx, 0.f);
}

TEST(SurfDescriptor, GradientPatchGivesHandComputedDescriptor) {
  // A horizontal ramp I = 2x: every Haar dx is 2 * (size/2) * size^2/2 > 0, dy = 0. Upright,
  // each sub-region gives (S, S, 0, 0) with S its Gaussian weight sum; after unit scaling
  // the descriptor is (w_r, w_r, 0, 0) / sqrt(2 sum w_r^2).
  cv::Mat image(101, 101, CV_8U);
  for (int y = 0; y < 101; ++y)
    for (int x = 0; x < 101; ++x) image.at<uint8_t>(y, x) = static_cast<uint8_t>(2 * x + 20);
  SurfKeypoint kp;
  kp.x = 50.f;
  kp.y = 50.f;
  kp.scale = 1.6f;  // Haar size 2 * round(1.6) = 4... (2s = 3.2 -> 4)
  kp.size = kp.scale * 9.f / 1.2f;
  std::vector<SurfKeypoint> kps = {kp};
  SurfOptions opt;
  opt.upright = true;
  const cv::Mat d = DescribeSurf(image, &kps, opt);
  ASSERT_EQ(d.rows, 1);
  ASSERT_EQ(d.cols, 64);
  // Hand value: sub-region weight sums of the Gaussian sigma = 3.3 (sample units) on the
  // 20x20 grid at (k - 9.5); the Haar response is the same constant at every sample.
  double w[16] = {};
  for (int v = 0; v < 20; ++v)
    for (int u = 0; u < 20; ++u)
      w[(v / 5) * 4 + u / 5] += std::exp(-((u - 9.5) * (u - 9.5) + (v - 9.5) * (v - 9.5)) / (2 * 3.3 * 3.3));
  double norm2 = 0;
  for (double x : w) norm2 += 2 * x * x;
  for (int r = 0; r < 16; ++r) {
    EXPECT_NEAR(d.at<float>(0, 4 * r + 0), w[r] / std::sqrt(norm2), 1e-5) << r;
    EXPECT_NEAR(d.at<float>(0, 4 * r + 1), w[r] / std::sqrt(norm2), 1e-5) << r;
    EXPECT_NEAR(d.at<float>(0, 4 * r + 2), 0.0, 1e-6) << r;
    EXPECT_NEAR(d.at<float>(0, 4 * r + 3), 0.0, 1e-6) << r;
  }
  // With orientation, the ramp's gradient points along +x: angle 0 (within a 5-degree bin).
  opt.upright = false;
  DescribeSurf(image, &kps, opt);
  EXPECT_TRUE(kps[0].angle < 5.f || kps[0].angle > 355.f) << kps[0].angle;
}

TEST(SurfDescriptor, VerticalRampRotatesTheDescriptor) {
  // I = 2y: gradient along +y, so the orientation is 90 degrees and, in the keypoint frame,
  // the response again lies along the first axis: same descriptor as the horizontal ramp.
  cv::Mat horizontal(101, 101, CV_8U), vertical(101, 101, CV_8U);
  for (int y = 0; y < 101; ++y)
    for (int x = 0; x < 101; ++x) {
      horizontal.at<uint8_t>(y, x) = static_cast<uint8_t>(2 * x + 20);
      vertical.at<uint8_t>(y, x) = static_cast<uint8_t>(2 * y + 20);
    }
  SurfKeypoint kp;
  kp.x = kp.y = 50.f;
  kp.scale = 2.f;
  SurfOptions opt;
  std::vector<SurfKeypoint> a = {kp}, b = {kp};
  const cv::Mat da = DescribeSurf(horizontal, &a, opt);
  const cv::Mat db = DescribeSurf(vertical, &b, opt);
  EXPECT_NEAR(b[0].angle, 90.f, 5.f);
  EXPECT_LT(cv::norm(da, db, cv::NORM_L2), 0.05);
}

SurfKeypoint StrongestOnBlob(double cx, double cy, double sigma, int size) {
  cv::Mat image(size, size, CV_8U);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      image.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(
          20 + 200 * std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (2 * sigma * sigma)));
  const std::vector<SurfKeypoint> kps = DetectSurf(image, SurfOptions());
  return kps.empty() ? SurfKeypoint{} : kps.front();
}

TEST(SurfDetector, FindsABlobAtItsPositionAndScaleCovariantly) {
  // Bright Gaussian blobs (Laplacian negative) found at sub-pixel accuracy. The box filters'
  // scale convention s = 1.2 L / 9 (the papers', and OpenCV's) is not the blob's sigma — the
  // det response of these filters peaks near s = 0.72 sigma (measured) — but it must be
  // covariant: a blob twice as large gives a scale twice as large.
  const SurfKeypoint small = StrongestOnBlob(60.3, 70.6, 3.0, 128);
  const SurfKeypoint large = StrongestOnBlob(120.7, 110.2, 6.0, 256);
  ASSERT_GT(small.scale, 0.f);
  ASSERT_GT(large.scale, 0.f);
  EXPECT_NEAR(small.x, 60.3, 0.3);
  EXPECT_NEAR(small.y, 70.6, 0.3);
  EXPECT_NEAR(large.x, 120.7, 0.3);
  EXPECT_NEAR(large.y, 110.2, 0.3);
  EXPECT_EQ(small.laplacian, -1);
  EXPECT_NEAR(large.scale / small.scale, 2.0, 0.2);
  EXPECT_NEAR(small.scale / 3.0, 0.72, 0.1);
}

TEST(SurfDetector, Rotation90GivesTheSameKeypointsRotated) {
  // Sizes divisible by 8 keep every octave's sample grid (centres step c + (step - 1) / 2)
  // symmetric under the rotation.
  const cv::Mat image = TexturedImage(320, 256, 7);
  cv::Mat rotated;
  cv::rotate(image, rotated, cv::ROTATE_90_CLOCKWISE);  // (x, y) -> (H - 1 - y, x)
  SurfOptions opt;
  opt.hessian_threshold = 50;
  const SurfFeatures a = DetectAndDescribeSurf(image, opt);
  const SurfFeatures b = DetectAndDescribeSurf(rotated, opt);
  ASSERT_GT(a.keypoints.size(), 100u);
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  int same_angle = 0, close_descriptor = 0;
  for (size_t i = 0; i < a.keypoints.size(); ++i) {
    const SurfKeypoint& p = a.keypoints[i];
    const float ex = 255.f - p.y, ey = p.x;
    size_t best = 0;
    float best_d = 1e9f;
    for (size_t j = 0; j < b.keypoints.size(); ++j) {
      const float d = std::hypot(b.keypoints[j].x - ex, b.keypoints[j].y - ey);
      if (d < best_d) best_d = d, best = j;
    }
    const SurfKeypoint& q = b.keypoints[best];
    ASSERT_LT(best_d, 1e-3f) << "keypoint " << i << " at (" << p.x << ", " << p.y << ")";
    EXPECT_NEAR(q.size, p.size, 1e-3f);
    EXPECT_NEAR(q.response, p.response, 1e-4f * p.response);
    EXPECT_EQ(q.laplacian, p.laplacian);
    const float turn = std::fmod(q.angle - p.angle + 720.f, 360.f);
    if (std::abs(turn - 90.f) < 6.f) ++same_angle;
    if (cv::norm(a.descriptors.row(static_cast<int>(i)), b.descriptors.row(static_cast<int>(best))) < 0.15)
      ++close_descriptor;
  }
  // Orientation bins and Haar boxes are symmetric under the rotation up to rounding ties;
  // measured: all 133 agree. Require 97 % so a tie or two cannot fail the test.
  EXPECT_GT(same_angle, 0.97 * a.keypoints.size());
  EXPECT_GT(close_descriptor, 0.97 * a.keypoints.size());
}

TEST(SurfDetector, BadInputIsHandled) {
  SurfOptions opt;
  EXPECT_TRUE(DetectAndDescribeSurf(cv::Mat(), opt).keypoints.empty());
  const cv::Mat tiny(8, 8, CV_8U, cv::Scalar(100));  // smaller than the first 9x9 filter
  const SurfFeatures f = DetectAndDescribeSurf(tiny, opt);
  EXPECT_TRUE(f.keypoints.empty());
  EXPECT_EQ(f.descriptors.rows, 0);
  const cv::Mat flat(200, 200, CV_8U, cv::Scalar(100));  // zero keypoints
  EXPECT_TRUE(DetectAndDescribeSurf(flat, opt).keypoints.empty());
  EXPECT_THROW(DetectSurf(cv::Mat(50, 50, CV_16U, cv::Scalar(1)), opt), InputError);
  SurfOptions bad;
  bad.octaves = 0;
  EXPECT_THROW(DetectSurf(flat, bad), InputError);
  // Keypoints at and beyond the border are described without reading outside the image.
  std::vector<SurfKeypoint> edge(3);
  edge[0].x = 0.f, edge[0].y = 0.f, edge[0].scale = 3.f;
  edge[1].x = 199.f, edge[1].y = 100.f, edge[1].scale = 10.f;
  edge[2].x = -50.f, edge[2].y = 500.f, edge[2].scale = 2.f;
  const cv::Mat textured = TexturedImage(200, 200, 3);
  const cv::Mat d = DescribeSurf(textured, &edge, opt);
  EXPECT_EQ(d.rows, 3);
  EXPECT_EQ(cv::norm(d.row(2)), 0.0);  // nothing of it inside the image
}

TEST(SurfDetector, IsDeterministicAndHonoursMaxKeypoints) {
  const cv::Mat image = TexturedImage(200, 160, 11);
  SurfOptions opt;
  const SurfFeatures a = DetectAndDescribeSurf(image, opt);
  const SurfFeatures b = DetectAndDescribeSurf(image, opt);
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  EXPECT_EQ(cv::norm(a.descriptors, b.descriptors, cv::NORM_INF), 0.0);
  opt.max_keypoints = 10;
  const SurfFeatures c = DetectAndDescribeSurf(image, opt);
  ASSERT_EQ(c.keypoints.size(), 10u);
  EXPECT_EQ(c.keypoints[9].response, a.keypoints[9].response);
  opt.extended = true;
  EXPECT_EQ(DetectAndDescribeSurf(image, opt).descriptors.cols, 128);
}

}  // namespace
}  // namespace vismap::features
