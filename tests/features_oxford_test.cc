// SURF on the real Oxford affine sets (Mikolajczyk et al., IJCV 2005): the behaviour of the
// papers' plots. Thresholds sit well inside the measured values (docs/features.md, OpenCV's
// filter geometry, default threshold 1550): boat 1->2 repeatability 59.0 %, matching score
// 38.2 %; boat 1->3 SURF score 29.5 % vs U-SURF 0.2 %; graf 1->2 55.8 % falling to 12.9 % at
// 1->6 (score 0.3 %); bikes 1->2 84.8 %, score 71.5 %. (The papers' geometry measured 56.5,
// 36.5, 33.1 / 0.0, 57.3 -> 15.3, 84.2 %.)
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/features/any_detector.h"
#include "pipeline/features/homography_eval.h"
#include "tests/test_data.h"

namespace vismap::features {
namespace {

cv::Mat Grey(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(m.empty()) << path;
  return m;
}

Eigen::Matrix3d Homography(const std::string& path) {
  std::ifstream in(path);
  Eigen::Matrix3d h;
  for (int i = 0; i < 9; ++i) in >> h(i / 3, i % 3);
  EXPECT_TRUE(in.good() || in.eof()) << path;
  return h;
}

HomographyEvalResult Pair(const std::string& dir, int n, bool upright) {
  AnyDetectorConfig config;
  config.upright = upright;
  config.max_keypoints = 3000;
  const cv::Mat a = Grey(dir + "/img1.png"), b = Grey(dir + "/img" + std::to_string(n) + ".png");
  return EvaluateHomographyPair(DetectAndDescribeAny(a, config), a.size(), DetectAndDescribeAny(b, config),
                                b.size(), Homography(dir + "/H1to" + std::to_string(n) + "p"));
}

// Repeatability of the strongest `count` of all maxima (threshold 0) of a SURF geometry.
double RepeatabilityAtCount(const std::string& dir, int n, const std::string& geometry, int count) {
  AnyDetectorConfig config;
  config.threshold = 0;
  config.max_keypoints = count;
  config.surf_geometry = geometry;
  const cv::Mat a = Grey(dir + "/img1.png"), b = Grey(dir + "/img" + std::to_string(n) + ".png");
  return EvaluateHomographyPair(DetectAndDescribeAny(a, config), a.size(), DetectAndDescribeAny(b, config),
                                b.size(), Homography(dir + "/H1to" + std::to_string(n) + "p"))
      .repeatability;
}

// The trade-off of features.surf.geometry (docs/features.md "Two geometries"): at equal counts
// (500) the papers' geometry keeps more of graf's 50-degree viewpoint change (img5, measured
// 28.9 % vs OpenCV's geometry 18.9 %) and of boat's 2.8x zoom (img6, 15.5 % vs 10.9 %).
// Margins about half the measured lead; both fail if the geometries were swapped or equal.
TEST(OxfordSurf, PapersGeometryIsMoreRepeatableUnderLargeViewpointAndZoom) {
  VISMAP_REAL_DATA(graf, "oxford-affine/graf");
  VISMAP_REAL_DATA(boat, "oxford-affine/boat");
  const double graf_papers = RepeatabilityAtCount(graf, 5, "papers", 500);
  const double graf_opencv = RepeatabilityAtCount(graf, 5, "opencv", 500);
  EXPECT_GT(graf_papers, 0.25);
  EXPECT_GT(graf_papers - graf_opencv, 0.05);
  const double boat_papers = RepeatabilityAtCount(boat, 6, "papers", 500);
  const double boat_opencv = RepeatabilityAtCount(boat, 6, "opencv", 500);
  EXPECT_GT(boat_papers, 0.135);
  EXPECT_GT(boat_papers - boat_opencv, 0.025);
}

TEST(OxfordSurf, BoatIsRepeatableAndUprightSurfLosesRotationInvariance) {
  VISMAP_REAL_DATA(dir, "oxford-affine/boat");
  const HomographyEvalResult surf12 = Pair(dir, 2, false);
  EXPECT_GT(surf12.repeatability, 0.45);
  EXPECT_GT(surf12.matching_score, 0.28);
  // img3 is zoomed and rotated by about 45 degrees: U-SURF's descriptor breaks.
  const HomographyEvalResult surf13 = Pair(dir, 3, false);
  const HomographyEvalResult upright13 = Pair(dir, 3, true);
  EXPECT_GT(surf13.matching_score, 0.25);
  EXPECT_LT(upright13.matching_score, 0.05);
  // Same detector: U-SURF's repeatability is SURF's.
  EXPECT_DOUBLE_EQ(upright13.repeatability, surf13.repeatability);
}

TEST(OxfordSurf, GraffitiFallsWithViewpointBikesStaysHigh) {
  VISMAP_REAL_DATA(graf, "oxford-affine/graf");
  VISMAP_REAL_DATA(bikes, "oxford-affine/bikes");
  const HomographyEvalResult g12 = Pair(graf, 2, false);
  const HomographyEvalResult g16 = Pair(graf, 6, false);
  EXPECT_GT(g12.repeatability, 0.45);
  EXPECT_LT(g16.repeatability, 0.5 * g12.repeatability);
  EXPECT_LT(g16.matching_score, 0.05);  // 60 degrees of viewpoint: measured 0.2 %
  const HomographyEvalResult b12 = Pair(bikes, 2, false);
  EXPECT_GT(b12.repeatability, 0.7);
  EXPECT_GT(b12.matching_score, 0.5);
}

TEST(OverlapError, HandValues) {
  EXPECT_DOUBLE_EQ(CircleOverlapError(30, 30, 0), 0.0);
  EXPECT_DOUBLE_EQ(CircleOverlapError(30, 60, 0), 0.75);  // 1 - 900 / 3600
  EXPECT_DOUBLE_EQ(CircleOverlapError(30, 30, 60), 1.0);
  // Two unit circles one radius apart: lens area 2 pi / 3 - sqrt(3) / 2.
  const double lens = 2 * M_PI / 3 - std::sqrt(3.0) / 2;
  EXPECT_NEAR(CircleOverlapError(1, 1, 1), 1 - lens / (2 * M_PI - lens), 1e-12);
}

}  // namespace
}  // namespace vismap::features
