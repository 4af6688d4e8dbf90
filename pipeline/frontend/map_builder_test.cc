#include "pipeline/frontend/map_builder.h"

#include <gtest/gtest.h>

#include <cstring>
#include <opencv2/imgproc.hpp>

#include "pipeline/features/frame_features.h"
#include "pipeline/frontend/test_scene.h"

namespace vismap::frontend {
namespace {

// One point seen from a keyframe, re-observed at a known corner of a second keyframe whose
// image is a ramp: with update_appearance its descriptor and patch become the new keyframe's.
class Reobservation : public ::testing::Test {
 protected:
  void SetUp() override {
    const KeyframeId first = map_.AddKeyframe(Keyframe());
    second_ = map_.AddKeyframe(Keyframe());
    MapPoint p;
    p.position_in_world = Eigen::Vector3d(0.2, -0.1, 4.0);
    p.descriptor.assign(64, 0.125f);
    p.patch.assign(64, 7);
    p.observations = {{first, CameraSide::kLeft, {344.5, 227.0}}};
    id_ = map_.AddPoint(p);
    image_ = cv::Mat(480, 640, CV_8UC1);
    for (int y = 0; y < image_.rows; ++y)
      for (int x = 0; x < image_.cols; ++x) image_.at<uint8_t>(y, x) = static_cast<uint8_t>((x + 2 * y) % 251);
    const Eigen::Vector2d pixel(345.0, 227.0);  // where the point projects (f = 500, c = 319.5, 239.5)
    features_.pixels[0] = {Eigen::Vector2d(100, 100), pixel};
    features_.descriptors[0] = cv::Mat(2, 64, CV_32F, cv::Scalar(0.0f));
    for (int k = 0; k < 64; ++k) features_.descriptors[0].at<float>(1, k) = 0.01f * k;
    match_ = {{id_, pixel, 10.0, 1}};
    options_.mode = "patch";  // the tracking matches only: no SURF search needed here
  }
  Map map_{testing::MakeRig()};
  KeyframeId second_;
  MapPointId id_;
  cv::Mat image_;
  KeyframeFeatures features_;
  std::vector<Association> match_;
  ReobservationOptions options_;
};

TEST_F(Reobservation, AppearanceStaysWithoutUpdate) {
  options_.update_appearance = false;
  const ReobservationSummary s =
      ReobserveInKeyframe(features_, second_, match_, {id_}, options_, true, image_, 8, &map_);
  EXPECT_EQ(s.observations_added, 1);
  EXPECT_EQ(map_.point(id_).observations.size(), 2u);
  EXPECT_EQ(map_.point(id_).descriptor, std::vector<float>(64, 0.125f));
  EXPECT_EQ(map_.point(id_).patch, std::vector<uint8_t>(64, 7));
}

TEST_F(Reobservation, AppearanceFollowsTheNewestKeyframe) {
  options_.update_appearance = true;
  ReobserveInKeyframe(features_, second_, match_, {id_}, options_, true, image_, 8, &map_);
  const MapPoint& p = map_.point(id_);
  ASSERT_EQ(p.descriptor.size(), 64u);
  for (int k = 0; k < 64; ++k) EXPECT_FLOAT_EQ(p.descriptor[k], 0.01f * k);
  // The 8x8 patch around (345, 227): rows 223..230, columns 341..348 of the ramp.
  ASSERT_EQ(p.patch.size(), 64u);
  EXPECT_EQ(p.patch[0], static_cast<uint8_t>((341 + 2 * 223) % 251));
  EXPECT_EQ(p.patch[63], static_cast<uint8_t>((348 + 2 * 230) % 251));
}

bool SameBits(const cv::Mat& a, const cv::Mat& b) {
  return a.size == b.size && a.type() == b.type() && a.isContinuous() && b.isContinuous() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

// A frame's keyframe inputs made ahead (PrepareRightKeyframeInputs and the left's DescribeCorners,
// issue 12) are what the keyframe makes itself: the lazily loaded right image and its corners, and
// both sides' descriptors, bit for bit, with the loaders called once.
TEST(PrepareKeyframeInputs, MakesWhatTheKeyframeWouldMake) {
  cv::Mat images[2] = {cv::Mat(240, 320, CV_8UC1), cv::Mat(240, 320, CV_8UC1)};
  cv::RNG rng(7);
  for (cv::Mat& image : images) {
    rng.fill(image, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(image, image, cv::Size(5, 5), 1.5);  // corners at several levels
  }
  const features::CornerOptions corner_options;
  constexpr double kScale = 1.5;
  int loads = 0, detections = 0;
  StereoFrame given;
  given.image[0] = images[0];
  given.corners[0] = features::DetectCorners(images[0], corner_options);
  given.load_right_image = [&] {
    ++loads;
    return images[1].clone();
  };
  given.detect_right_corners = [&](const cv::Mat& right) {
    ++detections;
    return features::DetectCorners(right, corner_options);
  };
  ASSERT_GT(given.corners[0].size(), 50u);

  StereoFrame storage;
  const KeyframeFeatures itself = DescribeKeyframe(WithRightImage(given, &storage), true, kScale);
  loads = detections = 0;
  StereoFrame prepared = given;
  PrepareRightKeyframeInputs(&prepared, true, kScale, 2);
  DescribeCorners(prepared, 0, kScale, 2);  // the left's, as KeyframeInputsAhead's worker
  EXPECT_EQ(loads, 1);
  EXPECT_EQ(detections, 1);
  EXPECT_EQ(prepared.corner_surf_scale, kScale);
  StereoFrame unused;
  EXPECT_EQ(&WithRightImage(prepared, &unused), &prepared);  // nothing left to load
  EXPECT_EQ(cv::norm(prepared.image[1], images[1], cv::NORM_INF), 0.0);
  const KeyframeFeatures ahead = DescribeKeyframe(prepared, true, kScale);
  EXPECT_EQ(loads, 1);  // read from the frame, not made again
  for (int side = 0; side < 2; ++side) {
    EXPECT_EQ(ahead.pixels[side], itself.pixels[side]) << side;
    ASSERT_GT(ahead.descriptors[side].rows, 50) << side;
    EXPECT_TRUE(SameBits(ahead.descriptors[side], itself.descriptors[side])) << side;
    EXPECT_TRUE(
        SameBits(prepared.corner_descriptors[side],
                 features::DescribeCornersWithSurf(prepared.image[side], prepared.corners[side], kScale)))
        << side;
  }

  // Without descriptors (Stereo PTAM) only the right image and corners are made.
  StereoFrame patches_only = given;
  PrepareRightKeyframeInputs(&patches_only, false, kScale, 1);
  EXPECT_FALSE(patches_only.image[1].empty());
  EXPECT_EQ(patches_only.corners[1].size(), prepared.corners[1].size());
  EXPECT_TRUE(patches_only.corner_descriptors[0].empty());
  EXPECT_TRUE(patches_only.corner_descriptors[1].empty());

  // The right image's part made from the loaders alone, before the frame, then taken in by the
  // frame (TakePreparedKeyframeInputs): the keyframe's features bit for bit, nothing made twice,
  // the frame's own left image and corners untouched, no left descriptors where none were made.
  StereoFrame loaders;
  loaders.load_right_image = given.load_right_image;
  loaders.detect_right_corners = given.detect_right_corners;
  loads = detections = 0;
  PrepareRightKeyframeInputs(&loaders, true, kScale, 1);
  StereoFrame later = given;
  later.load_right_image = []() -> cv::Mat {
    ADD_FAILURE() << "loaded again";
    return {};
  };
  later.detect_right_corners = [](const cv::Mat&) {
    ADD_FAILURE() << "detected again";
    return std::vector<features::Corner>();
  };
  TakePreparedKeyframeInputs(&loaders, &later, kScale);
  EXPECT_EQ(loads, 1);
  EXPECT_EQ(detections, 1);
  EXPECT_EQ(later.image[0].data, given.image[0].data);
  EXPECT_EQ(later.corners[0].size(), given.corners[0].size());
  EXPECT_TRUE(later.corner_descriptors[0].empty());
  StereoFrame later_storage;
  const KeyframeFeatures taken = DescribeKeyframe(WithRightImage(later, &later_storage), true, kScale);
  for (int side = 0; side < 2; ++side) {
    EXPECT_EQ(taken.pixels[side], itself.pixels[side]) << side;
    EXPECT_TRUE(SameBits(taken.descriptors[side], itself.descriptors[side])) << side;
  }
}

}  // namespace
}  // namespace vismap::frontend
