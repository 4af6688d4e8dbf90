// The `ba` stage end to end on a run folder made from a generated loop (drifted_loop.h): the
// drifted map as local_ba/, the loop as loop_candidates/loops.json, the true keyframe poses
// as TUM ground truth. Checks the correction, the counts, determinism, resumability and the
// CLI's one-line errors on bad input.
#include "pipeline/stages/full_ba_stage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>

#include "evaluation/trajectory_io.h"
#include "pipeline/core/artifact.h"
#include "pipeline/fusion/fusion_run.h"
#include "pipeline/loop/drifted_loop.h"
#include "pipeline/stages/full_ba_figures.h"
#include "pipeline/stages/track_outputs.h"
#include "pipeline/stages/track_stage.h"
#include "tests/cli_util.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

namespace fs = std::filesystem;

// Writes RUN/local_ba (map.bin, frame_anchors.csv with every keyframe a frame, manifest with
// the ground truth) and RUN/loop_candidates/loops.json; returns the number of duplicates.
// `edit` may change the map before it is written; `written` receives it.
int MakeRun(const std::string& run, const std::function<void(frontend::Map*)>& edit = {},
            frontend::Map* written = nullptr) {
  loop::testing::DriftedLoop s;
  loop::testing::MakeDriftedLoop(loop::testing::DriftedLoopOptions(), &s);
  if (edit) edit(&s.map);
  if (written) *written = s.map;
  fs::create_directories(run + "/local_ba");
  fs::create_directories(run + "/loop_candidates");
  WriteMapBinary(run + "/local_ba/map.bin", s.map);
  std::string anchors = "index,timestamp,reference_keyframe,qx,qy,qz,qw,tx,ty,tz\n";
  Trajectory truth;
  for (const auto& [id, kf] : s.map.keyframes()) {
    anchors += std::to_string(id.value) + "," + std::to_string(kf.timestamp) + "," +
               std::to_string(id.value) + ",0,0,0,1,0,0,0\n";
    PoseSample p;
    p.t = kf.timestamp;
    p.position = s.true_world_from_left[id.value].translation;
    p.rotation = s.true_world_from_left[id.value].rotation;
    truth.samples.push_back(p);
  }
  AtomicWriteFile(run + "/local_ba/frame_anchors.csv", anchors);
  WriteTum(run + "/truth.tum", truth);
  Manifest m;
  m.stage = "local_ba";
  m.format_version = kLocalBaFormatVersion;
  m.extra["dataset"] = {{"ground_truth", run + "/truth.tum"}, {"ground_truth_format", "tum"}};
  WriteManifest(run + "/local_ba", m);
  loop::WriteLoopsFile(run + "/loop_candidates/loops.json", {s.loop});
  return s.duplicates;
}

TEST(FullBaStage, ClosesTheGeneratedLoop) {
  const std::string run = testing::ScratchDir("run");
  const int duplicates = MakeRun(run);
  FullBaStageInputs in;
  in.run_dir = run;
  const FullBaStageResult r = RunFullBaStage(in);
  EXPECT_FALSE(r.skipped);
  for (const char* f : {"trajectory_frames.tum", "trajectory_keyframes.tum", "map.ply", "map.bin",
                        "loop_correction.csv", "last_camera.png", "manifest.json"}) {
    EXPECT_TRUE(fs::exists(run + "/full_ba/" + f)) << f;
  }
  const Manifest m = ReadManifest(run + "/full_ba", "full_ba", 1);
  const int64_t merged = m.counts.at("merged_duplicates");
  EXPECT_GE(merged, duplicates * 9 / 10);
  EXPECT_EQ(m.counts.at("map_points"),
            m.counts.at("map_points_before") - merged - m.counts.at("points_removed"));
  EXPECT_EQ(ReadMapBinary(run + "/full_ba/map.bin").points().size(),
            static_cast<size_t>(m.counts.at("map_points")));
  const Json& gt = m.extra["ground_truth"];
  std::printf("mean ATE %.4f -> %.4f m, last camera %.4f -> %.4f m, %lld iterations\n",
              gt["ate_mean_before_m"].get<double>(), gt["ate_mean_after_m"].get<double>(),
              gt["last_camera_error_before_m"].get<double>(), gt["last_camera_error_after_m"].get<double>(),
              static_cast<long long>(m.counts.at("iterations")));
  // Measured (seed 1, Sim(3) alignment): mean ATE 0.371 -> 0.0057 m, last camera 0.946 ->
  // 0.0042 m in 6 iterations; margins ~4x the measured after-values.
  EXPECT_GT(gt["last_camera_error_before_m"].get<double>(), 0.3);
  EXPECT_LT(gt["last_camera_error_after_m"].get<double>(), 0.02);
  EXPECT_LT(gt["ate_mean_after_m"].get<double>(), 0.02);

  // Resumable: the same inputs skip; other options recompute.
  EXPECT_TRUE(RunFullBaStage(in).skipped);
  in.options.ba.max_iterations = 3;
  EXPECT_FALSE(RunFullBaStage(in).skipped);
}

// Odometry factors (the odometry-factor fusion's local_ba/odometry_factors.csv) enter the
// full BA: true relative poses between consecutive keyframes keep the loop closed as well as
// without them; the same factors turned around (b_from_a given as a_from_b) with a strong
// weight pull the result off; "odometry_factors": false ignores the file.
TEST(FullBaStage, UsesTheOdometryFactorsOfLocalBa) {
  const std::string run = testing::ScratchDir("run");
  MakeRun(run);
  loop::testing::DriftedLoop s;
  loop::testing::MakeDriftedLoop(loop::testing::DriftedLoopOptions(), &s);
  auto write_factors = [&](bool inverted) {
    std::vector<frontend::RelativePoseFactor> factors;
    for (size_t i = 1; i < s.true_world_from_left.size(); ++i) {
      frontend::RelativePoseFactor f;
      f.a = frontend::KeyframeId(static_cast<int64_t>(i - 1));
      f.b = frontend::KeyframeId(static_cast<int64_t>(i));
      f.a_from_b = s.true_world_from_left[i - 1].Inverse() * s.true_world_from_left[i];
      if (inverted) f.a_from_b = f.a_from_b.Inverse();
      f.sqrt_information = frontend::Matrix6d::Identity() * 1000.0;  // 1 mm, 1 mrad
      factors.push_back(f);
    }
    AtomicWriteFile(run + "/local_ba/odometry_factors.csv", fusion::OdometryFactorsCsv(factors, s.map));
  };
  FullBaStageInputs in;
  in.run_dir = run;
  auto after = [&]() {
    RunFullBaStage(in);
    const Manifest m = ReadManifest(run + "/full_ba", "full_ba", 1);
    return std::make_pair(m.counts.at("odometry_factors"),
                          m.extra["ground_truth"]["ate_mean_after_m"].get<double>());
  };
  const auto without = after();
  write_factors(false);
  const auto with_true = after();
  write_factors(true);
  const auto with_inverted = after();
  in.options.odometry_factors = false;
  const auto ignored = after();
  std::printf("mean ATE after: no factors %.4f, true %.4f, inverted %.4f, ignored %.4f m\n", without.second,
              with_true.second, with_inverted.second, ignored.second);
  EXPECT_EQ(without.first, 0);
  EXPECT_EQ(with_true.first, static_cast<int64_t>(s.true_world_from_left.size()) - 1);
  EXPECT_EQ(ignored.first, 0);
  EXPECT_LT(with_true.second, 0.02);  // as ClosesTheGeneratedLoop's margin
  EXPECT_GT(with_inverted.second, 10 * with_true.second);
  EXPECT_EQ(ignored.second, without.second);
}

// The before/after figures are made by the run's evaluation rule: with the ground truth of a
// robot whose camera sits on a 0.75 m lever arm, the true camera poses score < 1 mm when the
// robot frame is compared and centimetres when the camera centres are (the thesis's rule).
TEST(FullBaStage, BeforeAfterComparesTheFrameTheEvaluationSays) {
  const std::string dir = testing::ScratchDir("frames");
  const Rigid3d robot_from_left(
      Eigen::Quaterniond(Eigen::Matrix3d((Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished())),
      Eigen::Vector3d(0.75, 0.0, 0.5));
  Trajectory gt, camera;
  for (int i = 0; i < 200; ++i) {  // a planar S-curve of the robot
    const double t = 0.1 * i, yaw = 0.8 * std::sin(0.15 * t);
    const Rigid3d world_from_robot(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                                   Eigen::Vector3d(0.5 * t, std::sin(0.2 * t), 0.0));
    PoseSample p{t, world_from_robot.translation, world_from_robot.rotation};
    gt.samples.push_back(p);
    const Rigid3d world_from_left = world_from_robot * robot_from_left;
    camera.samples.push_back({t, world_from_left.translation, world_from_left.rotation});
  }
  WriteTum(dir + "/gt.tum", gt);
  EvalOptions eval;
  eval.gt_format = "tum";
  eval.align = "se2";
  eval.plane_fit = true;
  eval.robot_from_est = robot_from_left;
  const std::optional<BeforeAfterErrors> robot =
      CompareBeforeAfter(camera, camera, dir + "/gt.tum", eval, dir + "/robot.png");
  eval.frame = "camera";
  const std::optional<BeforeAfterErrors> centres =
      CompareBeforeAfter(camera, camera, dir + "/gt.tum", eval, dir + "/camera.png");
  ASSERT_TRUE(robot && centres);
  EXPECT_EQ(robot->frame, "robot");
  EXPECT_EQ(centres->frame, "camera");
  EXPECT_LT(robot->ate_mean_after_m, 1e-3);
  EXPECT_LT(robot->last_camera_after_m, 1e-3);
  EXPECT_GT(centres->ate_mean_after_m, 0.01);
}

TEST(FullBaStage, SameBytesTwice) {
  const std::string run = testing::ScratchDir("run");
  MakeRun(run);
  FullBaStageInputs in;
  in.run_dir = run;
  RunFullBaStage(in);
  const std::string map1 = vismap::testing::Slurp(run + "/full_ba/map.bin");
  const std::string tum1 = vismap::testing::Slurp(run + "/full_ba/trajectory_frames.tum");
  in.force = true;
  RunFullBaStage(in);
  EXPECT_EQ(map1, vismap::testing::Slurp(run + "/full_ba/map.bin"));
  EXPECT_EQ(tum1, vismap::testing::Slurp(run + "/full_ba/trajectory_frames.tum"));
  EXPECT_FALSE(map1.empty());
}

// `vismap run` hands the track stage's map to the ba stage (MapAsStored) instead of its
// reading local_ba/map.bin back: the same map as read, so the same bytes. The map is edited as
// a tracker leaves one: removed points (ids no longer dense, which reading re-assigns), a
// synthetic point, one without a source keyframe, a pose whose quaternion is off unit length in
// the last bits (reading normalizes it again).
TEST(FullBaStage, TheMapHandedOverGivesTheBytesOfTheMapRead) {
  const auto edit = [](frontend::Map* map) {
    std::vector<frontend::MapPointId> ids;
    for (const auto& [id, p] : map->points()) ids.push_back(id);
    for (size_t i = 0; i < ids.size(); i += 7) map->RemovePoint(ids[i]);
    frontend::MapPoint& synthetic = map->mutable_point(ids[1]);
    synthetic.synthetic = true;
    map->mutable_point(ids[2]).source_keyframe = frontend::KeyframeId();
    const frontend::KeyframeId second = std::next(map->keyframes().begin())->first;
    map->mutable_keyframe(second).world_from_left.rotation.coeffs() *= 1.0 + 4e-16;
  };
  const std::string run = testing::ScratchDir("run");
  frontend::Map written(frontend::testing::MakeRig(false));
  MakeRun(run, edit, &written);
  ASSERT_LT(written.points().size(), static_cast<size_t>(written.points().rbegin()->first.value + 1));

  // The map itself: what map.bin holds, and the undistorted pixels map.bin does not hold.
  const frontend::Map read = ReadMapBinary(run + "/local_ba/map.bin");
  const frontend::Map handed = MapAsStored(written);
  const std::string dir = testing::ScratchDir("maps");
  WriteMapBinary(dir + "/read.bin", read);
  WriteMapBinary(dir + "/handed.bin", handed);
  EXPECT_TRUE(vismap::testing::Slurp(dir + "/handed.bin") == vismap::testing::Slurp(dir + "/read.bin"));
  ASSERT_EQ(handed.points().size(), read.points().size());
  for (auto a = handed.points().begin(), b = read.points().begin(); a != handed.points().end(); ++a, ++b) {
    ASSERT_EQ(a->first, b->first);
    ASSERT_EQ(a->second.observations.size(), b->second.observations.size());
    for (size_t k = 0; k < a->second.observations.size(); ++k)
      EXPECT_EQ(a->second.observations[k].ideal_pixel, b->second.observations[k].ideal_pixel);
  }
  EXPECT_EQ(handed.num_observations(), read.num_observations());

  // The stage: from the file, then forced with the map handed over.
  FullBaStageInputs in;
  in.run_dir = run;
  RunFullBaStage(in);
  const char* files[] = {"trajectory_frames.tum", "trajectory_keyframes.tum", "map.ply", "map.bin",
                         "loop_correction.csv",   "last_camera.png"};
  std::map<std::string, std::string> from_file;
  for (const char* f : files) from_file[f] = vismap::testing::Slurp(run + "/full_ba/" + f);
  const Json counts = ReadManifest(run + "/full_ba", "full_ba", 1).ToJson()["counts"];
  in.force = true;
  RunFullBaStage(in, MapAsStored(written));
  for (const char* f : files) EXPECT_TRUE(vismap::testing::Slurp(run + "/full_ba/" + f) == from_file[f]) << f;
  EXPECT_EQ(ReadManifest(run + "/full_ba", "full_ba", 1).ToJson()["counts"], counts);
  EXPECT_GT(counts["merged_duplicates"].get<int64_t>(), 0);
}

TEST(FullBaStage, BadInputIsOneLine) {
  const std::string empty = testing::ScratchDir("empty");
  vismap::testing::CommandResult r = vismap::testing::RunVismap("ba --run " + empty);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(vismap::testing::CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("vismap: error: " + empty + "/local_ba/manifest.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(empty + "/full_ba"));

  const std::string run = testing::ScratchDir("run");
  MakeRun(run);
  AtomicWriteFile(run + "/loop_candidates/loops.json", "{\"format_version\": 1, \"loops\": [{\"query\": 3");
  r = vismap::testing::RunVismap("ba --run " + run);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(vismap::testing::CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("vismap: error: " + run + "/loop_candidates/loops.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(run + "/full_ba"));

  // A loop naming a keyframe the map does not have.
  loop::AcceptedLoop wrong;
  wrong.query = frontend::KeyframeId(500);
  wrong.match = frontend::KeyframeId(0);
  loop::WriteLoopsFile(run + "/loop_candidates/loops.json", {wrong});
  r = vismap::testing::RunVismap("ba --run " + run);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("keyframe 500"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(run + "/full_ba"));
}

}  // namespace
}  // namespace vismap
