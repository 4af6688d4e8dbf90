#include "pipeline/features/frame_features.h"

#include <gtest/gtest.h>

#include <cstring>

#include "pipeline/core/errors.h"
#include "pipeline/features/test_images.h"

namespace vismap::features {
namespace {

TEST(FrameFeatures, SerializationRoundTripsExactly) {
  FeatureOptions options;
  options.surf_keypoints = true;
  options.patches = true;
  options.corner_surf_scale = 2.0;
  options.corner_surf_both_cameras = true;
  FrameFeatures frame;
  frame.frame_index = 7;
  frame.timestamp = 12.25;
  frame.left = ComputeCameraFeatures(TexturedTestImage(200, 150, 1), options, false);
  frame.right = ComputeCameraFeatures(TexturedTestImage(200, 150, 2), options, true);
  ASSERT_GT(frame.left.surf.size(), 10u);
  ASSERT_GT(frame.left.corners.size(), 10u);
  EXPECT_EQ(frame.left.patches.size(), frame.left.corners.size() * 64);
  ASSERT_EQ(frame.right.corner_descriptors.rows, static_cast<int>(frame.right.corners.size()));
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
  ASSERT_EQ(back.left.corners.size(), frame.left.corners.size());
  for (size_t i = 0; i < back.left.corners.size(); ++i) {
    const Corner &a = back.left.corners[i], &b = frame.left.corners[i];
    EXPECT_EQ(a.x, b.x);  // recomputed from the level coordinates: bit-equal
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.level_x, b.level_x);
    EXPECT_EQ(a.level_y, b.level_y);
    EXPECT_EQ(a.level, b.level);
    EXPECT_EQ(a.score, b.score);
  }
  // Descriptors read back exactly.
  EXPECT_EQ(cv::norm(back.right.corner_descriptors, frame.right.corner_descriptors, cv::NORM_INF), 0.0);
  EXPECT_EQ(SerializeFrameFeatures(back), bytes);
  // Truncated or padded payloads are input errors, not crashes.
  EXPECT_THROW(ParseFrameFeatures(bytes.substr(0, bytes.size() / 2), "mem"), InputError);
  EXPECT_THROW(ParseFrameFeatures(bytes + "x", "mem"), InputError);
  EXPECT_THROW(ParseFrameFeatures("", "mem"), InputError);
}

// Only what the options ask for (issue 12): by default corners alone; corner descriptors of
// the left camera only unless "both"; the configuration JSON (the stage's hash) changes with
// what is computed and holds no SURF options that change nothing.
TEST(FrameFeatures, ComputesOnlyWhatTheOptionsAskFor) {
  const cv::Mat image = TexturedTestImage(200, 150, 3);
  FeatureOptions options;
  const CameraFeatures plain = ComputeCameraFeatures(image, options);
  EXPECT_GT(plain.corners.size(), 10u);
  EXPECT_TRUE(plain.surf.empty());
  EXPECT_TRUE(plain.patches.empty());
  EXPECT_TRUE(plain.corner_descriptors.empty());
  options.corner_surf_scale = 2.0;
  EXPECT_EQ(ComputeCameraFeatures(image, options, false).corner_descriptors.rows,
            static_cast<int>(plain.corners.size()));
  EXPECT_TRUE(ComputeCameraFeatures(image, options, true).corner_descriptors.empty());
  // The corners are the same whatever else is computed.
  options.surf_keypoints = options.patches = true;
  const CameraFeatures full = ComputeCameraFeatures(image, options, false);
  ASSERT_EQ(full.corners.size(), plain.corners.size());
  EXPECT_EQ(full.corners.back().x, plain.corners.back().x);
  EXPECT_FALSE(full.surf.empty());

  FeatureOptions a, b;
  b.surf.hessian_threshold = 400;  // not computed: same configuration
  EXPECT_EQ(a.ToJson(), b.ToJson());
  b.surf_keypoints = true;
  EXPECT_NE(a.ToJson(), b.ToJson());
  FeatureOptions left, both;
  left.corner_surf_scale = both.corner_surf_scale = 2.0;
  both.corner_surf_both_cameras = true;
  EXPECT_NE(left.ToJson(), both.ToJson());
  EXPECT_EQ(FeatureOptions::FromJson(both.ToJson(), "cfg").ToJson(), both.ToJson());
}

// Upright corner SURF: the window is not turned (every corner's angle 0), so the rows differ
// from the oriented ones but equal DescribeSurf's upright rows; the option is in the
// configuration only when on (the oriented variants' hashes do not move).
TEST(FrameFeatures, UprightCornerSurfSkipsTheOrientation) {
  const cv::Mat image = TexturedTestImage(200, 150, 3);
  FeatureOptions options;
  options.corner_surf_scale = 2.0;
  const CameraFeatures oriented = ComputeCameraFeatures(image, options, false);
  options.corner_surf_upright = true;
  const CameraFeatures upright = ComputeCameraFeatures(image, options, false);
  ASSERT_EQ(upright.corners.size(), oriented.corners.size());
  ASSERT_EQ(upright.corner_descriptors.rows, oriented.corner_descriptors.rows);
  EXPECT_GT(cv::norm(upright.corner_descriptors, oriented.corner_descriptors, cv::NORM_INF), 0.05);
  std::vector<SurfKeypoint> keypoints = CornerSurfKeypoints(upright.corners, 2.0);
  SurfOptions surf;
  surf.upright = true;
  const cv::Mat expected = DescribeSurf(image, &keypoints, surf);
  EXPECT_EQ(cv::norm(upright.corner_descriptors, expected, cv::NORM_INF), 0.0);
  for (const SurfKeypoint& k : keypoints) ASSERT_EQ(k.angle, 0.f);
  FeatureOptions plain;
  plain.corner_surf_scale = 2.0;
  EXPECT_FALSE(plain.ToJson().contains("corner_surf_upright"));
  EXPECT_NE(plain.ToJson(), options.ToJson());
  EXPECT_TRUE(FeatureOptions::FromJson(options.ToJson(), "cfg").corner_surf_upright);
}

// The tracker describes a keyframe's corners on several threads (issue 12): each chunk's rows
// must be the serial call's, byte for byte, whatever the thread count.
TEST(FrameFeatures, CornerDescriptorsOnThreadsAreTheSerialBytes) {
  const cv::Mat image = TexturedTestImage(320, 240, 5);
  FeatureOptions options;
  const CameraFeatures c = ComputeCameraFeatures(image, options, false);
  ASSERT_GT(c.corners.size(), 200u);
  const cv::Mat serial = DescribeCornersWithSurf(image, c.corners, 2.0, false, 1);
  ASSERT_EQ(serial.rows, static_cast<int>(c.corners.size()));
  for (int threads : {2, 3, 8}) {
    const cv::Mat parallel = DescribeCornersWithSurf(image, c.corners, 2.0, false, threads);
    ASSERT_EQ(parallel.rows, serial.rows) << threads;
    ASSERT_EQ(parallel.cols, serial.cols) << threads;
    ASSERT_TRUE(parallel.isContinuous() && serial.isContinuous());
    EXPECT_EQ(std::memcmp(parallel.data, serial.data, serial.total() * serial.elemSize()), 0) << threads;
  }
  // Its Haar response maps give the bits of the integral image's box sums (DescribeSurf without maps).
  std::vector<SurfKeypoint> keypoints = CornerSurfKeypoints(c.corners, 2.0);
  const cv::Mat direct = DescribeSurf(IntegralImage(image), &keypoints, SurfOptions());
  ASSERT_EQ(direct.rows, serial.rows);
  EXPECT_EQ(std::memcmp(direct.data, serial.data, serial.total() * serial.elemSize()), 0);
  // Not all rows alike (a worker with an empty integral image would give zero rows).
  EXPECT_GT(cv::norm(serial.row(serial.rows - 1)), 0.5);
  EXPECT_GT(cv::norm(DescribeCornersWithSurf(image, c.corners, 2.0, false, 2).row(serial.rows - 1)), 0.5);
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
  o.surf_keypoints = true;  // "surf" is in the JSON only when computed
  o.surf.hessian_threshold = 250;
  o.corners.detector = CornerDetector::kHarris;
  const FeatureOptions back = FeatureOptions::FromJson(o.ToJson(), "cfg");
  EXPECT_EQ(back.surf.hessian_threshold, 250);
  EXPECT_EQ(back.corners.detector, CornerDetector::kHarris);
  EXPECT_EQ(back.ToJson(), o.ToJson());
  EXPECT_THROW(FeatureOptions::FromJson(Json{{"surf", {{"treshold", 1}}}}, "cfg"), InputError);
  EXPECT_THROW(FeatureOptions::FromJson(Json{{"patch_size", 7}}, "cfg"), InputError);
  EXPECT_THROW(FeatureOptions::FromJson(Json{{"surf", {{"octaves", "four"}}}}, "cfg"), InputError);
  // The SURF geometry is part of the options, and of the features stage's config hash whenever
  // SURF keypoints are computed (without them it changes no byte the stage writes).
  EXPECT_EQ(o.ToJson()["surf"]["geometry"], "opencv");
  FeatureOptions papers = FeatureOptions::FromJson(Json{{"surf", {{"geometry", "papers"}}}}, "cfg");
  EXPECT_EQ(papers.surf.geometry, SurfGeometry::kPapers);
  EXPECT_EQ(papers.ToJson(), FeatureOptions().ToJson());
  papers.surf_keypoints = true;
  FeatureOptions opencv;
  opencv.surf_keypoints = true;
  EXPECT_NE(papers.ToJson(), opencv.ToJson());
  EXPECT_THROW(FeatureOptions::FromJson(Json{{"surf", {{"geometry", "wide"}}}}, "cfg"), InputError);
  EXPECT_THROW(FeatureOptions::FromJson(Json{{"corner_surf_cameras", "right"}}, "cfg"), InputError);
  // right_camera: in the config hash only when "keyframes" (every existing hash unchanged).
  const FeatureOptions left_only = FeatureOptions::FromJson(Json{{"right_camera", "keyframes"}}, "cfg");
  EXPECT_TRUE(left_only.right_camera_keyframes_only);
  EXPECT_EQ(left_only.ToJson()["right_camera"], "keyframes");
  EXPECT_FALSE(FeatureOptions().ToJson().contains("right_camera"));
  EXPECT_EQ(FeatureOptions::FromJson(Json{{"right_camera", "every_frame"}}, "cfg").ToJson(),
            FeatureOptions().ToJson());
  EXPECT_THROW(FeatureOptions::FromJson(Json{{"right_camera", "never"}}, "cfg"), InputError);
  // corner_descriptors: likewise only when "memory", and with corner descriptors to keep.
  const FeatureOptions memory =
      FeatureOptions::FromJson(Json{{"corner_surf_scale", 2.0}, {"corner_descriptors", "memory"}}, "cfg");
  EXPECT_FALSE(memory.corner_descriptors_stored);
  EXPECT_EQ(memory.ToJson()["corner_descriptors"], "memory");
  EXPECT_FALSE(FeatureOptions().ToJson().contains("corner_descriptors"));
  EXPECT_EQ(FeatureOptions::FromJson(Json{{"corner_descriptors", "stored"}}, "cfg").ToJson(),
            FeatureOptions().ToJson());
  EXPECT_EQ(FeatureOptions::FromJson(Json{{"corner_descriptors", "memory"}}, "cfg").ToJson(),
            FeatureOptions().ToJson());  // no corner descriptors: the same files
  EXPECT_THROW(FeatureOptions::FromJson(Json{{"corner_descriptors", "disk"}}, "cfg"), InputError);
}

}  // namespace
}  // namespace vismap::features
