#include "pipeline/features/stereo_matching.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "pipeline/core/errors.h"
#include "pipeline/features/surf.h"
#include "pipeline/features/test_images.h"

namespace vismap::features {
namespace {

// A pinhole camera without distortion, principal point at the image centre.
PinholeCamera Pinhole(int width, int height, double focal_px) {
  PinholeCamera cam;
  cam.width = width;
  cam.height = height;
  cam.fx = cam.fy = focal_px;
  cam.cx = width / 2.0;
  cam.cy = height / 2.0;
  return cam;
}

TEST(StereoGeometry, FundamentalFromCalibrationPutsProjectionsOnTheLine) {
  const PinholeCamera cam = Pinhole(640, 480, 500);
  const Rigid3d right_from_left(Eigen::Matrix3d(Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.2, 1, 0.1).normalized())),
                                Eigen::Vector3d(-0.18, 0.01, 0.02));
  const StereoGeometry g = StereoGeometry::FromCalibration(cam, cam, right_from_left);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2), depth(2, 20);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d p_left(u(rng), u(rng), depth(rng));
    const Eigen::Vector2d l = cam.ProjectIdeal(p_left), r = cam.ProjectIdeal(right_from_left * p_left);
    EXPECT_LT(g.EpipolarDistance(cv::Point2f(l.x(), l.y()), cv::Point2f(r.x(), r.y())), 1e-3);
    // A point 5 px off the projection, perpendicular-ish, is off the line.
    EXPECT_GT(g.EpipolarDistance(cv::Point2f(l.x(), l.y()), cv::Point2f(r.x(), r.y() + 5)), 3.0);
  }
}

// A calibrated (not rectified) rig: MatchStereo scans only the rows the epipolar line can reach
// (EpipolarRows); the matches must be those of the whole scan, written out here by brute force.
TEST(MatchStereo, CalibratedRigMatchesAreThoseOfTheWholeScan) {
  PinholeCamera cam = Pinhole(1241, 376, 718);
  cam.cx = 620;  // KITTI's
  const Rigid3d right_from_left(
      Eigen::Matrix3d(Eigen::AngleAxisd(0.01, Eigen::Vector3d(0.3, 1, 0.2).normalized())),
      Eigen::Vector3d(-0.54, 0.004, 0.003));
  const StereoGeometry g = StereoGeometry::FromCalibration(cam, cam, right_from_left);
  ASSERT_FALSE(g.rectified);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(0, 1241), uy(0, 376), depth(2, 40);
  std::normal_distribution<float> noise(0.f, 0.05f), descriptor(0.f, 0.2f);
  StereoSide left, right;
  const int dims = 64, n = 700;
  left.descriptors.create(n, dims, CV_32F);
  right.descriptors.create(2 * n, dims, CV_32F);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_left =
        depth(rng) * Eigen::Vector3d((ux(rng) - cam.cx) / cam.fx, (uy(rng) - cam.cy) / cam.fy, 1.0);
    const Eigen::Vector2d l = cam.ProjectIdeal(p_left), r = cam.ProjectIdeal(right_from_left * p_left);
    left.points.emplace_back(l.x(), l.y());
    right.points.emplace_back(r.x() + noise(rng), r.y() + noise(rng));  // its match, within the band
    right.points.emplace_back(ux(rng), uy(rng));                        // a distractor anywhere
    for (int k = 0; k < dims; ++k) {
      left.descriptors.at<float>(i, k) = descriptor(rng);
      right.descriptors.at<float>(2 * i, k) = left.descriptors.at<float>(i, k) + 0.3f * descriptor(rng);
      right.descriptors.at<float>(2 * i + 1, k) = descriptor(rng);
    }
  }
  StereoMatchOptions options;
  options.laplacian = false;
  options.max_descriptor_distance = 1.5;  // random descriptors: let most best matches through
  const std::vector<StereoMatch> matches = MatchStereo(left, right, g, options);

  // Brute force: every right point for every left point, the same tests.
  std::vector<StereoMatch> expected_best;
  for (int li = 0; li < n; ++li) {
    float c1 = std::numeric_limits<float>::infinity(), c2 = c1;
    int best = -1;
    for (int ri = 0; ri < 2 * n; ++ri) {
      const double disparity = static_cast<double>(left.points[li].x) - right.points[ri].x;
      if (std::abs(disparity) > options.max_disparity) continue;
      if (!(g.EpipolarDistance(left.points[li], right.points[ri]) <= options.epipolar_band)) continue;
      float sum = 0.f;
      for (int k = 0; k < dims; ++k) {
        const float d = left.descriptors.at<float>(li, k) - right.descriptors.at<float>(ri, k);
        sum += d * d;
      }
      const float cost = std::sqrt(sum);
      if (cost < c1) {
        c2 = c1;
        c1 = cost;
        best = ri;
      } else if (cost < c2) {
        c2 = cost;
      }
    }
    if (best < 0 || c1 > options.max_descriptor_distance) continue;
    if (std::isfinite(c2) && !(c1 < options.ratio * c2)) continue;
    expected_best.push_back({li, best, c1, 0.f, 0.f});
  }
  std::vector<StereoMatch> expected;
  for (const StereoMatch& m : expected_best) {
    bool owner = true;
    for (const StereoMatch& o : expected_best)
      owner &= !(o.right == m.right && (o.cost < m.cost || (o.cost == m.cost && o.left < m.left)));
    if (owner) expected.push_back(m);
  }
  ASSERT_GT(expected.size(), 300u);  // most true pairs found: the test has something to lose
  ASSERT_EQ(matches.size(), expected.size());
  for (size_t k = 0; k < matches.size(); ++k) {
    EXPECT_EQ(matches[k].left, expected[k].left);
    EXPECT_EQ(matches[k].right, expected[k].right);
    EXPECT_EQ(matches[k].cost, expected[k].cost);
  }
}

// Rectified pair with a constant disparity of 12 px: right(x) = left(x + 12).
TEST(MatchStereo, RectifiedDescriptorAndPatchMatchesHaveTheTrueDisparity) {
  const cv::Mat left = TexturedTestImage(300, 200, 21);
  const cv::Mat right = left(cv::Rect(12, 0, 288, 200)).clone();
  SurfOptions surf;
  const SurfFeatures fl = DetectAndDescribeSurf(left, surf), fr = DetectAndDescribeSurf(right, surf);
  StereoSide sl, sr;
  for (const SurfKeypoint& k : fl.keypoints) sl.points.emplace_back(k.x, k.y), sl.laplacian.push_back(k.laplacian);
  for (const SurfKeypoint& k : fr.keypoints) sr.points.emplace_back(k.x, k.y), sr.laplacian.push_back(k.laplacian);
  sl.descriptors = fl.descriptors;
  sr.descriptors = fr.descriptors;
  StereoMatchOptions opt;
  opt.max_disparity = 50;
  const std::vector<StereoMatch> m = MatchStereo(sl, sr, StereoGeometry::Rectified(), opt);
  ASSERT_GT(m.size(), 30u);
  int exact = 0;
  for (const StereoMatch& x : m) {
    EXPECT_LE(x.epipolar_distance, opt.epipolar_band);
    exact += std::abs(x.disparity - 12.f) < 0.5f;
  }
  EXPECT_GE(exact, 0.95 * m.size());
  // Patch cost on integer corners.
  StereoSide pl, pr;
  for (int y = 20; y < 180; y += 17)
    for (int x = 40; x < 260; x += 23) {
      Patch p;
      ASSERT_TRUE(ExtractPatch(left, x, y, 8, &p));
      pl.points.emplace_back(x, y), pl.patches.push_back(p);
      ASSERT_TRUE(ExtractPatch(right, x - 12, y, 8, &p));
      pr.points.emplace_back(x - 12, y), pr.patches.push_back(p);
    }
  opt.cost = StereoCost::kPatch;
  const std::vector<StereoMatch> pm = MatchStereo(pl, pr, StereoGeometry::Rectified(), opt);
  ASSERT_EQ(pm.size(), pl.points.size());
  for (const StereoMatch& x : pm) {
    EXPECT_EQ(x.right, x.left);
    EXPECT_FLOAT_EQ(x.cost, 0.f);
  }
}

TEST(UndistortPixels, RecoversTheIdealProjection) {
  PinholeCamera cam = Pinhole(640, 480, 400);
  cam.kc = {-0.3, 0.1, 0.001, -0.002, 0.0};
  std::vector<cv::Point2f> distorted;
  std::vector<Eigen::Vector2d> ideal;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.5, -0.3, 2.0), Eigen::Vector3d(-1.0, 0.6, 3.0)}) {
    const Eigen::Vector2d d = cam.Project(p);
    distorted.emplace_back(d.x(), d.y());
    ideal.push_back(cam.ProjectIdeal(p));
  }
  const std::vector<cv::Point2f> u = UndistortPixels(distorted, cam);
  ASSERT_EQ(u.size(), 2u);
  for (size_t i = 0; i < u.size(); ++i) {
    EXPECT_GT(std::hypot(distorted[i].x - ideal[i].x(), distorted[i].y - ideal[i].y()), 2.0);  // distortion matters (3 and 8 px)
    EXPECT_NEAR(u[i].x, ideal[i].x(), 1e-3);
    EXPECT_NEAR(u[i].y, ideal[i].y(), 1e-3);
  }
}

TEST(MatchStereo, EmptyAndInconsistentInput) {
  StereoSide a, b;
  EXPECT_TRUE(MatchStereo(a, b, StereoGeometry::Rectified(), StereoMatchOptions()).empty());
  a.points = {{1, 1}};
  b.points = {{1, 1}};
  EXPECT_THROW(MatchStereo(a, b, StereoGeometry::Rectified(), StereoMatchOptions()), InputError);
  StereoMatchOptions bad;
  bad.epipolar_band = 0;
  EXPECT_THROW(MatchStereo(StereoSide(), StereoSide(), StereoGeometry::Rectified(), bad), InputError);
}

}  // namespace
}  // namespace vismap::features
