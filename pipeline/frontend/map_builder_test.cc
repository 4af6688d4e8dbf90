#include "pipeline/frontend/map_builder.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace vismap::frontend
