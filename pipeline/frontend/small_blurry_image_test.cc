#include "pipeline/frontend/small_blurry_image.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pipeline/core/geometry.h"
#include "pipeline/frontend/test_scene.h"

namespace vismap::frontend {
namespace {

// Smooth random texture (blobs a few tens of pixels wide), seeded.
cv::Mat Texture(uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat noise(480, 640, CV_32F);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::Mat smooth;
  cv::GaussianBlur(noise, smooth, cv::Size(0, 0), 12.0);
  cv::normalize(smooth, smooth, 0, 255, cv::NORM_MINMAX);
  cv::Mat out;
  smooth.convertTo(out, CV_8U);
  return out;
}

TEST(SmallBlurryImage, IsSmallZeroMeanAndKnowsItsScale) {
  const SmallBlurryImage sbi(Texture(1), SmallBlurryImageOptions());
  EXPECT_EQ(sbi.image().cols, 40);
  EXPECT_EQ(sbi.image().rows, 30);
  EXPECT_NEAR(cv::mean(sbi.image())[0], 0.0, 1e-3);
  EXPECT_DOUBLE_EQ(sbi.scale_x(), 16.0);
  EXPECT_GT(sbi.stddev(), 1.0);
}

TEST(SmallBlurryImage, RecoversKnownImagePlaneWarp) {
  const cv::Mat ref = Texture(2);
  // current(W(x)) = reference(x) with W a 2.5 deg rotation about the centre plus (24, -16) px.
  const double theta = 2.5 * M_PI / 180.0, tx = 24.0, ty = -16.0;
  const cv::Point2f centre(319.5f, 239.5f);
  cv::Mat m =
      cv::getRotationMatrix2D(centre, -theta * 180.0 / M_PI, 1.0);  // OpenCV: positive = counter-clockwise
  m.at<double>(0, 2) += tx;
  m.at<double>(1, 2) += ty;
  cv::Mat cur;
  cv::warpAffine(ref, cur, m, ref.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const SmallBlurryImageOptions o;
  const Se2Alignment a =
      AlignSmallBlurryImages(SmallBlurryImage(ref, o), SmallBlurryImage(cur, o), o.max_iterations);
  ASSERT_TRUE(a.ok);
  EXPECT_LE(a.iterations, 10);
  EXPECT_LT(a.rms_after, 0.3 * a.rms_before);
  // Measured within 0.03 full px and 0.05 deg; bounds: 0.02 small px (0.3 full px), 0.15 deg.
  EXPECT_NEAR(a.tx, tx / 16.0, 0.02);
  EXPECT_NEAR(a.ty, ty / 16.0, 0.02);
  EXPECT_NEAR(a.theta, theta, 0.15 * M_PI / 180.0);
}

TEST(SmallBlurryImage, RecoversCameraRotationOfAPureRotationHomography) {
  const PinholeCamera cam = testing::MakeRig().left;
  const cv::Mat ref = Texture(3);
  const SmallBlurryImageOptions o;
  const SmallBlurryImage ref_sbi(ref, o);
  for (const Eigen::Vector3d& omega_deg :
       {Eigen::Vector3d(0.0, 3.0, 0.0), Eigen::Vector3d(-1.5, 2.0, 1.0), Eigen::Vector3d(1.0, -4.0, -2.0)}) {
    const Eigen::Matrix3d cur_from_ref = So3Exp(omega_deg * M_PI / 180.0);
    // A pure rotation maps pixels by H = K R K^-1.
    const Eigen::Matrix3d h = cam.K() * cur_from_ref * cam.K().inverse();
    cv::Mat hcv(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) hcv.at<double>(r, c) = h(r, c);
    cv::Mat cur;
    cv::warpPerspective(ref, cur, hcv, ref.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    const Se2Alignment a = AlignSmallBlurryImages(ref_sbi, SmallBlurryImage(cur, o), o.max_iterations);
    ASSERT_TRUE(a.ok);
    const Eigen::Matrix3d estimate = RotationFromAlignment(a, ref_sbi, cam);
    const double err_deg = RotationAngle(estimate.transpose() * cur_from_ref) * 180.0 / M_PI;
    // Measured 0.08-0.17 deg for these 2.7-4.6 deg rotations (an SE(2) warp only approximates
    // the homography); 0.3 deg is twice the worst, about a pixel at f = 500.
    EXPECT_LT(err_deg, 0.3) << omega_deg.transpose();
  }
}

TEST(SmallBlurryImage, FlatFrameIsNotAligned) {
  const SmallBlurryImageOptions o;
  const cv::Mat black = cv::Mat::zeros(480, 640, CV_8U);
  const Se2Alignment a =
      AlignSmallBlurryImages(SmallBlurryImage(Texture(4), o), SmallBlurryImage(black, o), 10);
  EXPECT_FALSE(a.ok);
  EXPECT_TRUE(RotationFromAlignment(a, SmallBlurryImage(black, o), testing::MakeRig().left).isIdentity());
}

}  // namespace
}  // namespace vismap::frontend
