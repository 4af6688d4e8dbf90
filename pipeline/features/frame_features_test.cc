#include "pipeline/features/frame_features.h"

#include <gtest/gtest.h>

#include "pipeline/core/errors.h"
#include "pipeline/features/test_images.h"

namespace vismap::features {
namespace {

TEST(FrameFeatures, SerializationRoundTripsExactly) {
  FeatureOptions options;
  FrameFeatures frame;
  frame.frame_index = 7;
  frame.timestamp = 12.25;
  frame.left = ComputeCameraFeatures(TexturedTestImage(200, 150, 1), options);
  frame.right = ComputeCameraFeatures(TexturedTestImage(200, 150, 2), options);
  ASSERT_GT(frame.left.surf.size(), 10u);
  ASSERT_GT(frame.left.corners.size(), 10u);
  EXPECT_EQ(frame.left.patches.size(), frame.left.corners.size() * 64);
  const std::string bytes = SerializeFrameFeatures(frame);
  const FrameFeatures back = ParseFrameFeatures(bytes, "mem");
  EXPECT_EQ(back.frame_index, 7);
  EXPECT_EQ(back.timestamp, 12.25);
  ASSERT_EQ(back.right.surf.size(), frame.right.surf.size());
  for (size_t i = 0; i < back.right.surf.size(); ++i) {
    EXPECT_EQ(back.right.surf[i].x, frame.right.surf[i].x);
    EXPECT_EQ(back.right.surf[i].laplacian, frame.right.surf[i].laplacian);
  }
  EXPECT_EQ(cv::norm(back.left.surf_descriptors, frame.left.surf_descriptors, cv::NORM_INF), 0.0);
  EXPECT_EQ(back.left.patches, frame.left.patches);
  EXPECT_EQ(back.left.corners.back().level, frame.left.corners.back().level);
  EXPECT_EQ(SerializeFrameFeatures(back), bytes);
  // Truncated or padded payloads are input errors, not crashes.
  EXPECT_THROW(ParseFrameFeatures(bytes.substr(0, bytes.size() / 2), "mem"), InputError);
  EXPECT_THROW(ParseFrameFeatures(bytes + "x", "mem"), InputError);
  EXPECT_THROW(ParseFrameFeatures("", "mem"), InputError);
}

TEST(FrameFeatures, EmptyImageGivesEmptyFeatures) {
  const CameraFeatures c = ComputeCameraFeatures(cv::Mat(), FeatureOptions());
  EXPECT_TRUE(c.surf.empty());
  EXPECT_TRUE(c.corners.empty());
  FrameFeatures f;
  f.left = c;
  f.right = c;
  EXPECT_TRUE(ParseFrameFeatures(SerializeFrameFeatures(f), "mem").left.surf.empty());
}

TEST(FeatureOptions, JsonRoundTripAndUnknownKeys) {
  FeatureOptions o;
  o.surf.hessian_threshold = 250;
  o.corners.detector = CornerDetector::kHarris;
  const FeatureOptions back = FeatureOptions::FromJson(o.ToJson(), "cfg");
  EXPECT_EQ(back.surf.hessian_threshold, 250);
  EXPECT_EQ(back.corners.detector, CornerDetector::kHarris);
  EXPECT_EQ(back.ToJson(), o.ToJson());
  EXPECT_THROW(FeatureOptions::FromJson(Json{{"surf", {{"treshold", 1}}}}, "cfg"), InputError);
  EXPECT_THROW(FeatureOptions::FromJson(Json{{"patch_size", 7}}, "cfg"), InputError);
  EXPECT_THROW(FeatureOptions::FromJson(Json{{"surf", {{"octaves", "four"}}}}, "cfg"), InputError);
  // The SURF geometry is part of the options (and so of the features stage's config hash).
  EXPECT_EQ(o.ToJson()["surf"]["geometry"], "opencv");
  const FeatureOptions papers = FeatureOptions::FromJson(Json{{"surf", {{"geometry", "papers"}}}}, "cfg");
  EXPECT_EQ(papers.surf.geometry, SurfGeometry::kPapers);
  EXPECT_NE(papers.ToJson(), FeatureOptions().ToJson());
  EXPECT_THROW(FeatureOptions::FromJson(Json{{"surf", {{"geometry", "wide"}}}}, "cfg"), InputError);
}

}  // namespace
}  // namespace vismap::features
