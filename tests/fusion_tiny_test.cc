// The odometry fusion (docs/fusion.md) end to end on the `tiny` synthetic preset: 40 black
// frames crossed on odometry without a re-initialization and within the odometry error
// model's bound; a dataset without odometry runs as vision only, byte for byte; odometry that
// does not overlap the images is one clear error.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "datasets/dataset.h"
#include "datasets/synth/synth.h"
#include "evaluation/trajectory_io.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/text_table.h"
#include "pipeline/frontend/tracker.h"
#include "pipeline/fusion/fusion_run.h"
#include "pipeline/stages/track_stage.h"
#include "pipeline/stages/variant.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

using frontend::FrameStatus;

std::string VariantPath(const std::string& name) {
  return std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/" + name;
}

// The tiny preset's first `frames` frames, rendered once per test binary.
const synth::SynthSummary& TinyData(int frames) {
  static std::map<int, synth::SynthSummary> written;
  if (!written.count(frames)) {
    synth::SynthConfig config = synth::PresetConfig("tiny");
    config.max_frames = frames;
    written[frames] =
        synth::WriteSynthDataset(config, testing::ScratchDir("fusion_tiny_" + std::to_string(frames)));
  }
  return written[frames];
}

Rigid3d PoseOf(const PoseSample& s) { return Rigid3d(s.rotation, s.position); }

TEST(FusionTiny, FortyBlackFramesCrossedOnOdometry) {
  const int n = 85, first_black = 20, end_black = 60;
  const synth::SynthSummary& data = TinyData(n);
  const std::unique_ptr<StereoDataset> dataset = OpenDataset(data.descriptor_path);
  const Variant variant = LoadVariant(VariantPath("surf_ptam_fusion.json"));
  const fusion::FusionRun run = fusion::PrepareFusion(variant.fusion, *dataset, n, data.descriptor_path);
  ASSERT_TRUE(run.hook) << run.mode;
  EXPECT_EQ(run.covered_frames, n);
  const StereoCalibration& c = dataset->calibration();
  frontend::Tracker tracker(frontend::StereoRig{c.left, c.right, c.right_from_left}, variant.track);
  tracker.SetHook(run.hook.get());
  for (int i = 0; i < n; ++i) {
    frontend::StereoFrame frame;
    frame.index = dataset->frames()[i].index;
    frame.timestamp = dataset->frames()[i].timestamp;
    dataset->LoadFrame(i, &frame.image[0], &frame.image[1]);
    if (i >= first_black && i < end_black) {
      frame.image[0].setTo(0);
      frame.image[1].setTo(0);
    }
    for (int side = 0; side < 2; ++side)
      frame.corners[side] = features::DetectCorners(frame.image[side], variant.features.corners);
    tracker.ProcessFrame(frame);
  }

  // No gap and no new gauge: every black frame on odometry, vision again right after.
  const std::vector<frontend::FrameResult>& results = tracker.results();
  ASSERT_EQ(static_cast<int>(results.size()), n);
  int on_odometry = 0, tracked_after = 0;
  for (const frontend::FrameResult& r : results) {
    EXPECT_NE(r.status, FrameStatus::kReinitialized) << r.index;
    EXPECT_NE(r.status, FrameStatus::kLost) << r.index;
    if (r.index >= first_black && r.index < end_black) {
      EXPECT_EQ(r.status, FrameStatus::kOdometry) << r.index;
    }
    on_odometry += r.status == FrameStatus::kOdometry;
    tracked_after += r.index >= end_black + 5 && r.status == FrameStatus::kTracked;
  }
  EXPECT_EQ(on_odometry, end_black - first_black);  // the textured frames all track
  EXPECT_EQ(tracked_after, n - end_black - 5);
  EXPECT_EQ(tracker.anchors().size(), 1u);
  const fusion::FusionSummary& summary = run.hook->summary();
  EXPECT_EQ(summary.frames_on_odometry, end_black - first_black);
  EXPECT_GE(summary.weak_keyframes, 3);  // ~2.4 m in the dark, a keyframe each 0.4 m
  EXPECT_GT(summary.synthetic_points, 0);
  int synthetic_in_map = 0;
  for (const auto& [id, p] : tracker.map().points()) synthetic_in_map += p.synthetic;
  EXPECT_GT(synthetic_in_map, 0);

  // The error across the gap against the error model. True left-camera poses in the synth
  // world; the tracker's world is the first frame's left camera.
  TrajectoryReadOptions tum;
  tum.format = "tum";
  const Trajectory truth = ReadTrajectory(dataset->extra_files().at("camera_poses_tum"), tum);
  std::map<int, Rigid3d> true_pose;  // by frame index
  for (const PoseSample& s : truth.samples) {
    for (int i = 0; i < n; ++i) {
      if (std::abs(dataset->frames()[i].timestamp - s.t) < 1e-6) true_pose[i] = PoseOf(s);
    }
  }
  ASSERT_EQ(static_cast<int>(true_pose.size()), n);
  // The displacement from the last textured frame before the gap to the last black one, in the
  // final trajectory (each frame anchored to its keyframe's bundle-adjusted pose), carried into the true
  // world by frame a's pose (so its orientation error is vision's): what the odometry (and the BA of the weak
  // keyframes) added. The wheel model bounds it in the floor plane (the world's x, y); planar odometry knows
  // nothing of the floor's ridges, so the vertical error is bounded by the pitch at frame a (a ridge's plus
  // vibration) swung over the gap, plus a ridge's height.
  const int a = first_black - 1, b = end_black - 1;
  const Rigid3d pose_a = tracker.AnchoredPose(results[a]), pose_b = tracker.AnchoredPose(results[b]);
  const Rigid3d true_from_estimated = true_pose[a] * pose_a.Inverse();
  const Eigen::Vector3d estimated = true_from_estimated.rotation * (pose_b.translation - pose_a.translation);
  const Eigen::Vector3d actual = true_pose[b].translation - true_pose[a].translation;
  double length = 0.0, turned = 0.0;
  for (int i = a; i < b; ++i) {
    length += (true_pose[i + 1].translation - true_pose[i].translation).norm();
    turned += RotationAngle((true_pose[i].rotation.inverse() * true_pose[i + 1].rotation).toRotationMatrix());
  }
  const synth::SynthConfig config = synth::PresetConfig("tiny");
  const synth::OdometryErrorModel odo = config.odometry.Scaled(config.odometry_noise_scale);
  const double scale = 0.5 * (std::abs(odo.scale_right) + std::abs(odo.scale_left));
  const double heading_per_m = std::abs(odo.scale_right - odo.scale_left) / odo.wheel_base_m;
  // Bias: scale error along the path, heading drift (per metre and per radian turned) swung
  // over the rest of it; white noise of both wheels at 3 sigma.
  const double plane_bound = scale * length + (heading_per_m * length + scale * turned) * length / 2 +
                             3.0 * odo.noise_per_sqrt_m * std::sqrt(length);
  const double pitch = (config.motion.bump_pitch_deg + 3.0 * config.motion.vibration_deg) * M_PI / 180.0;
  const double vertical_bound = std::sin(pitch) * length + config.motion.bump_height_m;
  const double plane_error = (estimated - actual).head<2>().norm();
  const double vertical_error = std::abs((estimated - actual).z());
  std::printf(
      "gap %.2f m, %.2f rad: error in the plane %.4f m (wheel model bound %.4f m), vertical %.4f m (bound "
      "%.4f m)\n",
      length, turned, plane_error, plane_bound, vertical_error, vertical_bound);
  // Measured (seed 1): gap 2.77 m, 0.10 rad; in the plane 0.0176 m against the bound 0.0228 m
  // (odometry alone: 0.0130 m), vertical 0.0026 m against 0.0756 m. Bounds from the model,
  // not from the measurement.
  EXPECT_GT(length, 2.0);
  EXPECT_LT(plane_error, plane_bound);
  EXPECT_LT(vertical_error, vertical_bound);
}

// A copy of the tiny descriptor with its odometry replaced (`odometry` object) beside it.
std::string DescriptorWithOdometry(const std::string& descriptor, const Json& odometry,
                                   const std::string& name) {
  Json j = ReadJsonFile(descriptor);
  j["odometry"] = odometry;
  const std::string path = descriptor.substr(0, descriptor.rfind('/')) + "/" + name;
  std::ofstream(path) << j.dump(2);
  return path;
}

// A dataset without odometry (as KITTI): the fusion variant runs as vision only, byte for
// byte the SURF PTAM trajectory and map, and says so in the manifest.
TEST(FusionTiny, WithoutOdometryTheFusionVariantIsVisionOnly) {
  const synth::SynthSummary& data = TinyData(85);
  const std::string descriptor =
      DescriptorWithOdometry(data.descriptor_path, {{"path", ""}}, "no_odometry.json");
  std::map<std::string, std::string> trajectory, map_ply;
  for (const std::string name : {"surf_ptam", "surf_ptam_fusion", "surf_ptam_fusion_odometry"}) {
    TrackStageInputs in;
    in.dataset_descriptor = descriptor;
    in.variant = LoadVariant(VariantPath(name + ".json"));
    in.run_dir = testing::ScratchDir("fusion_no_odometry_" + name);
    in.max_frames = 25;
    RunTrackStage(in);
    trajectory[name] = ReadTextFile(in.run_dir + "/local_ba/trajectory_frames.tum");
    map_ply[name] = ReadTextFile(in.run_dir + "/local_ba/map.ply");
    const Manifest m = ReadManifest(in.run_dir + "/local_ba", "local_ba", kLocalBaFormatVersion);
    EXPECT_EQ(m.extra["fusion"]["mode"].get<std::string>(),
              name == "surf_ptam" ? "vision only (the variant does not enable fusion)"
                                  : "vision only (the dataset has no odometry)");
    EXPECT_FALSE(std::filesystem::exists(in.run_dir + "/local_ba/trajectory_odometry.tum"));
  }
  EXPECT_GT(trajectory["surf_ptam"].size(), 1000u);
  for (const std::string name : {"surf_ptam_fusion", "surf_ptam_fusion_odometry"}) {
    EXPECT_EQ(trajectory[name], trajectory["surf_ptam"]) << name;
    EXPECT_EQ(map_ply[name], map_ply["surf_ptam"]) << name;
  }
}

// Odometry whose times do not overlap the images: one line naming the descriptor.
TEST(FusionTiny, OdometryNotOverlappingTheImagesIsOneClearError) {
  const synth::SynthSummary& data = TinyData(85);
  const std::string dir = data.descriptor_path.substr(0, data.descriptor_path.rfind('/'));
  // The same samples a day later.
  std::ofstream(dir + "/late-ODOMETRY_XYT.csv") << "1300086400.0,1,0,0,0,0,0\n1300086401.0,2,0,0,0.1,0,0\n";
  const std::string descriptor =
      DescriptorWithOdometry(data.descriptor_path, {{"path", "late-ODOMETRY_XYT.csv"}}, "late_odometry.json");
  TrackStageInputs in;
  in.dataset_descriptor = descriptor;
  in.variant = LoadVariant(VariantPath("surf_ptam_fusion.json"));
  in.run_dir = testing::ScratchDir("fusion_late_odometry");
  in.max_frames = 5;
  try {
    RunTrackStage(in);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find(descriptor + ": the odometry (2 samples"), 0u) << what;
    EXPECT_NE(what.find("does not overlap the images"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_FALSE(std::filesystem::exists(in.run_dir + "/local_ba/manifest.json"));  // nothing half-written
}

}  // namespace
}  // namespace vismap
