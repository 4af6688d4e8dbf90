// Loop correction on a generated loop with known drift (drifted_loop.h): duplicate merge,
// pose-graph initialization and full-loop BA.
#include "pipeline/loop/full_ba.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "pipeline/loop/drifted_loop.h"
#include "pipeline/loop/duplicate_merge.h"
#include "pipeline/loop/pose_graph.h"

namespace vismap::loop {
namespace {

using frontend::CameraSide;
using frontend::KeyframeId;
using frontend::MapPointId;

TEST(DuplicateMerge, MergesTheSplitTracksKeepingEveryObservation) {
  testing::DriftedLoop s;
  testing::MakeDriftedLoop(testing::DriftedLoopOptions(), &s);
  ASSERT_GT(s.duplicates, 50);
  // Observations per generated world point before the merge.
  std::map<int, size_t> observations_of_world;
  std::map<int, int> copies;
  for (const auto& [id, p] : s.map.points()) {
    observations_of_world[s.world_point.at(id)] += p.observations.size();
    ++copies[s.world_point.at(id)];
  }
  const int64_t observations_before = s.map.num_observations();
  const size_t points_before = s.map.points().size();
  DuplicateMergeOptions options;
  options.refinement.max_final_sigma_px = 1e9;  // keep every localization (outliers checked below)
  const DuplicateMergeSummary summary = MergeLoopDuplicates(s.loop, options, &s.map);
  std::printf("duplicates %d merged %d localized %d outliers %d\n", s.duplicates, summary.merged,
              summary.localized_keyframes, summary.outliers_removed);
  EXPECT_GE(summary.merged, s.duplicates * 9 / 10);
  EXPECT_EQ(s.map.points().size(), points_before - summary.merged - summary.points_removed);
  EXPECT_EQ(s.map.num_observations(), observations_before - summary.outliers_removed);
  std::map<int, int> remaining;
  for (const auto& [id, p] : s.map.points()) ++remaining[s.world_point.at(id)];
  int merged_pairs = 0;
  for (const auto& [id, p] : s.map.points()) {
    const int world = s.world_point.at(id);
    std::set<std::pair<int64_t, int>> views;
    for (const auto& o : p.observations) {
      EXPECT_TRUE(views.insert({o.keyframe.value, static_cast<int>(o.camera)}).second)
          << "point " << id.value << " observed twice in keyframe " << o.keyframe.value;
    }
    if (copies[world] == 2 && remaining[world] == 1) {
      ++merged_pairs;  // both copies' observations, less what the localization removed
      EXPECT_LE(p.observations.size(), observations_of_world[world]);
      if (summary.outliers_removed == 0) {
        EXPECT_EQ(p.observations.size(), observations_of_world[world]);
      }
    }
  }
  // Every merge joined the two copies of one world point: none joined different points.
  EXPECT_EQ(merged_pairs, summary.merged);
}

TEST(PoseGraph, RemovesTheAccumulatedDrift) {
  testing::DriftedLoop s;
  testing::MakeDriftedLoop(testing::DriftedLoopOptions(), &s);
  double mean_before = 0, last_before = 0, mean_after = 0, last_after = 0;
  testing::KeyframeErrors(s, &mean_before, &last_before);
  const PoseGraphSummary summary = InitializeByPoseGraph({s.loop}, PoseGraphOptions(), &s.map);
  ASSERT_TRUE(summary.success);
  testing::KeyframeErrors(s, &mean_after, &last_after);
  std::printf("pose graph: mean %.3f -> %.3f m, last %.3f -> %.3f m, %d iterations\n", mean_before,
              mean_after, last_before, last_after, summary.iterations);
  // Measured (seed 1): mean 1.037 -> 0.096 m, last 1.913 -> 0.000 m (the loop edge is exact).
  EXPECT_GT(last_before, 1.5);  // the drift is there
  EXPECT_LT(last_after, 0.05);
  EXPECT_LT(mean_after, 0.15);  // what is left is spread along the loop; full BA removes it
  EXPECT_EQ(summary.loop_edges, 1);
  EXPECT_EQ(summary.odometry_edges, 119);
}

TEST(FullBa, ClosesTheLoop) {
  testing::DriftedLoop s;
  testing::MakeDriftedLoop(testing::DriftedLoopOptions(), &s);
  DuplicateMergeOptions merge;
  MergeLoopDuplicates(s.loop, merge, &s.map);
  InitializeByPoseGraph({s.loop}, PoseGraphOptions(), &s.map);
  double mean_pg = 0, last_pg = 0, mean_after = 0, last_after = 0;
  testing::KeyframeErrors(s, &mean_pg, &last_pg);
  const frontend::LocalBaSummary summary = RunFullBundleAdjustment(FullBaOptions(), {}, &s.map);
  testing::KeyframeErrors(s, &mean_after, &last_after);
  std::printf(
      "full BA: mean %.4f -> %.4f m, last %.4f -> %.4f m, %d iterations, rms %.3f -> %.3f px, cost %.1f -> "
      "%.1f\n",
      mean_pg, mean_after, last_pg, last_after, summary.iterations, summary.initial_rms_px,
      summary.final_rms_px, summary.initial_cost, summary.final_cost);
  // Measured (seed 1): mean 0.096 -> 0.0082 m in 6 iterations, RMS 1.56 -> 0.64 px (0.5 px noise).
  ASSERT_TRUE(summary.success);
  EXPECT_LT(mean_after, 0.02);
  EXPECT_LT(last_after, 0.02);
  EXPECT_LT(summary.final_rms_px, 0.8);
  EXPECT_LE(summary.iterations, 20);
}

// Same input, same bytes: the whole correction twice.
TEST(FullBa, IsDeterministic) {
  std::vector<double> poses[2];
  for (int run = 0; run < 2; ++run) {
    testing::DriftedLoop s;
    testing::MakeDriftedLoop(testing::DriftedLoopOptions(), &s);
    MergeLoopDuplicates(s.loop, DuplicateMergeOptions(), &s.map);
    InitializeByPoseGraph({s.loop}, PoseGraphOptions(), &s.map);
    RunFullBundleAdjustment(FullBaOptions(), {}, &s.map);
    for (const auto& [id, kf] : s.map.keyframes()) {
      for (int k = 0; k < 3; ++k) poses[run].push_back(kf.world_from_left.translation[k]);
      poses[run].push_back(kf.world_from_left.rotation.w());
    }
    for (const auto& [id, p] : s.map.points()) poses[run].push_back(p.position_in_world.x());
  }
  EXPECT_EQ(poses[0], poses[1]);
}

// Our Levenberg-Marquardt (schur_lm) on the full BA: with 120 keyframes its reduced system is
// the sparse one (CHOLMOD), above the dense form's 64 poses. It takes Ceres's sparse_schur
// iterations up to rounding, relative-pose factors included (true relative poses of every
// fifth keyframe pair, which couple poses no point couples), and the same bytes on 1 and 3
// threads.
TEST(FullBa, SchurLmFollowsCeresSparseSchur) {
  struct Result {
    std::vector<double> values;
    frontend::LocalBaSummary summary;
  };
  const auto run = [](const std::string& solver, int threads) {
    testing::DriftedLoop s;
    testing::MakeDriftedLoop(testing::DriftedLoopOptions(), &s);
    MergeLoopDuplicates(s.loop, DuplicateMergeOptions(), &s.map);
    InitializeByPoseGraph({s.loop}, PoseGraphOptions(), &s.map);
    std::vector<frontend::RelativePoseFactor> factors;
    for (int i = 0; i + 7 < static_cast<int>(s.map.keyframes().size()); i += 5) {
      frontend::RelativePoseFactor f;
      f.a = KeyframeId(i);
      f.b = KeyframeId(i + 7);
      f.a_from_b = s.true_world_from_left[i].Inverse() * s.true_world_from_left[i + 7];
      f.sqrt_information = 100.0 * frontend::RelativePoseFactor().sqrt_information;
      factors.push_back(f);
    }
    FullBaOptions options;
    options.linear_solver = solver;
    Result r;
    r.summary = RunFullBundleAdjustment(options, factors, &s.map, threads);
    for (const auto& [id, kf] : s.map.keyframes()) {
      for (int k = 0; k < 3; ++k) r.values.push_back(kf.world_from_left.translation[k]);
      for (int k = 0; k < 4; ++k) r.values.push_back(kf.world_from_left.rotation.coeffs()[k]);
    }
    for (const auto& [id, p] : s.map.points())
      for (int k = 0; k < 3; ++k) r.values.push_back(p.position_in_world[k]);
    return r;
  };
  const Result ceres = run("sparse_schur", 1);
  const Result ours = run("schur_lm", 1);
  ASSERT_TRUE(ceres.summary.success);
  ASSERT_TRUE(ours.summary.success);
  EXPECT_GT(ceres.summary.relative_pose_factors, 20);
  EXPECT_EQ(ours.summary.iterations, ceres.summary.iterations);
  EXPECT_NEAR(ours.summary.final_cost, ceres.summary.final_cost, 1e-9 * ceres.summary.final_cost);
  ASSERT_EQ(ours.values.size(), ceres.values.size());
  double max_difference = 0.0;
  for (size_t i = 0; i < ours.values.size(); ++i)
    max_difference = std::max(max_difference, std::abs(ours.values[i] - ceres.values[i]));
  std::printf("schur_lm against sparse_schur: %d iterations each, cost %.9g vs %.9g, max difference %.3g\n",
              ours.summary.iterations, ours.summary.final_cost, ceres.summary.final_cost, max_difference);
  // Rounding only: the two factorizations differ in their last bits, which a few iterations
  // carry no further than 1e-9 (metres, unit quaternions).
  EXPECT_LT(max_difference, 1e-9);
  EXPECT_EQ(run("schur_lm", 3).values, ours.values);
}

// Two points seen in the same image are two features: never merged, even with equal
// descriptors and positions.
TEST(DuplicateMerge, RefusesPointsSeenInOneImage) {
  testing::DriftedLoopOptions o;
  o.keyframes = 40;
  o.points = 1500;
  testing::DriftedLoop s;
  testing::MakeDriftedLoop(o, &s);
  // Give one start copy an extra observation in the end keyframe where its end copy is seen.
  MapPointId end_copy, start_copy;
  for (const auto& [id, p] : s.map.points()) {
    for (const auto& [other, q] : s.map.points()) {
      if (other != id && s.world_point.at(other) == s.world_point.at(id) && p.source_keyframe.value > 30 &&
          q.source_keyframe.value == 0) {
        end_copy = id;
        start_copy = other;
      }
    }
    if (end_copy.valid()) break;
  }
  ASSERT_TRUE(end_copy.valid());
  const frontend::Observation shared = s.map.point(end_copy).observations.front();
  ASSERT_TRUE(s.map.AddObservation(start_copy,
                                   {shared.keyframe, shared.camera, shared.pixel + Eigen::Vector2d(3, 0)}));
  const DuplicateMergeSummary summary = MergeLoopDuplicates(s.loop, DuplicateMergeOptions(), &s.map);
  EXPECT_GE(summary.rejected_shared_view, 1);
  EXPECT_TRUE(s.map.HasPoint(end_copy));
  EXPECT_TRUE(s.map.HasPoint(start_copy));
  EXPECT_GT(summary.merged, 10);
}

}  // namespace
}  // namespace vismap::loop
