// The `ba` stage end to end on a run folder made from a generated loop (drifted_loop.h): the
// drifted map as local_ba/, the loop as loop_candidates/loops.json, the true keyframe poses
// as TUM ground truth. Checks the correction, the counts, determinism, resumability and the
// CLI's one-line errors on bad input.
#include "pipeline/stages/full_ba_stage.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "evaluation/trajectory_io.h"
#include "pipeline/core/artifact.h"
#include "pipeline/loop/drifted_loop.h"
#include "pipeline/stages/track_outputs.h"
#include "pipeline/stages/track_stage.h"
#include "tests/cli_util.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

namespace fs = std::filesystem;

// Writes RUN/local_ba (map.bin, frame_anchors.csv with every keyframe a frame, manifest with
// the ground truth) and RUN/loop_candidates/loops.json; returns the number of duplicates.
int MakeRun(const std::string& run) {
  loop::testing::DriftedLoop s;
  loop::testing::MakeDriftedLoop(loop::testing::DriftedLoopOptions(), &s);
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
