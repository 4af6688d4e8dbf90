#include "pipeline/frontend/local_ba.h"

#include <gtest/gtest.h>

#include <iostream>
#include <random>
#include <set>
#include <thread>

#include "pipeline/frontend/test_scene.h"

namespace vismap::frontend {
namespace {

struct BaScene {
  Map map{testing::MakeRig(true)};
  std::vector<Rigid3d> true_world_from_left;
  std::map<MapPointId, Eigen::Vector3d> true_points;
  std::set<std::tuple<int64_t, int64_t, int>> outliers;  // (point, keyframe, camera)
};

// 14 keyframes 0.4 m apart in a corridor, 0.5 px noise, 5 % gross outliers (10-40 px).
// Keyframes from `first_perturbed` on start 5 cm / 1 deg off, every point 5 cm off.
void MakeBaScene(BaScene* s, int first_perturbed, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  s->true_world_from_left = testing::PathPoses(14, 0.4, 0.02);
  std::vector<KeyframeId> kfs;
  for (size_t i = 0; i < s->true_world_from_left.size(); ++i) {
    Keyframe kf;
    kf.frame_index = static_cast<int>(i);
    kf.world_from_left = s->true_world_from_left[i];
    if (static_cast<int>(i) >= first_perturbed) {
      kf.world_from_left = kf.world_from_left * Rigid3d::Exp(testing::RandomTwist(&rng, 0.03, 0.01));
    }
    kfs.push_back(s->map.AddKeyframe(kf));
  }
  const StereoRig& rig = s->map.rig();
  for (const Eigen::Vector3d& p_world : testing::CorridorPoints(&rng, 2500, 0.0, 20.0)) {
    MapPoint mp;
    std::vector<bool> bad;
    for (size_t i = 0; i < kfs.size(); ++i) {
      const Eigen::Vector3d in_left = s->true_world_from_left[i].Inverse() * p_world;
      for (CameraSide side : {CameraSide::kLeft, CameraSide::kRight}) {
        const Eigen::Vector3d in_cam = side == CameraSide::kLeft ? in_left : rig.right_from_left * in_left;
        if (in_cam.z() < 0.5 || in_cam.z() > 15.0) continue;
        const Eigen::Vector2d px = rig.camera(side).Project(in_cam);
        if (!rig.camera(side).InImage(px, 2.0)) continue;
        Eigen::Vector2d measured = px + Eigen::Vector2d(noise(rng), noise(rng));
        const bool outlier = u(rng) < 0.05;
        if (outlier) {
          const double angle = 2.0 * M_PI * u(rng);
          measured += (10.0 + 30.0 * u(rng)) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        }
        mp.observations.push_back({kfs[i], side, measured});
        bad.push_back(outlier);
      }
    }
    if (mp.observations.size() < 4) continue;
    mp.position_in_world = p_world + 0.05 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng)) / 0.5;
    const MapPointId id = s->map.AddPoint(mp);
    s->true_points[id] = p_world;
    for (size_t k = 0; k < bad.size(); ++k) {
      if (bad[k]) {
        s->outliers.insert(
            {id.value, mp.observations[k].keyframe.value, static_cast<int>(mp.observations[k].camera)});
      }
    }
  }
}

double PoseError(const Rigid3d& a, const Rigid3d& b) { return (a.translation - b.translation).norm(); }

TEST(LocalBa, WindowHasLastKeyframesFreeAndTheirCoObserversFixed) {
  Map map(testing::MakeRig());
  std::vector<KeyframeId> k;
  for (int i = 0; i < 5; ++i) k.push_back(map.AddKeyframe(Keyframe()));
  MapPoint a, b, c;
  a.observations = {{k[0], CameraSide::kLeft, {0, 0}},
                    {k[3], CameraSide::kLeft, {0, 0}}};  // links k0 to the window
  b.observations = {{k[1], CameraSide::kLeft, {0, 0}},
                    {k[2], CameraSide::kRight, {0, 0}}};  // outside the window
  c.observations = {{k[3], CameraSide::kLeft, {0, 0}}, {k[4], CameraSide::kRight, {0, 0}}};
  const MapPointId ia = map.AddPoint(a), ib = map.AddPoint(b), ic = map.AddPoint(c);
  const LocalBaConfig w = SelectLocalWindow(map, 2);
  EXPECT_EQ(w.free_keyframes, (std::set<KeyframeId>{k[3], k[4]}));
  EXPECT_EQ(w.fixed_keyframes, (std::set<KeyframeId>{k[0]}));
  EXPECT_EQ(w.points, (std::set<MapPointId>{ia, ic}));
  EXPECT_EQ(w.points.count(ib), 0u);
  // A window covering the whole map fixes its oldest keyframe (the world origin).
  const LocalBaConfig all = SelectLocalWindow(map, 10);
  EXPECT_EQ(all.fixed_keyframes, (std::set<KeyframeId>{k[0]}));
  EXPECT_EQ(all.free_keyframes.size(), 4u);
}

TEST(LocalBa, RecoversPerturbedWindowAndRemovesOutliers) {
  BaScene s;
  MakeBaScene(&s, /*first_perturbed=*/4, 41);
  const LocalBaConfig config = SelectLocalWindow(s.map, 10);
  ASSERT_EQ(config.free_keyframes.size(), 10u);
  ASSERT_FALSE(config.fixed_keyframes.empty());
  std::map<KeyframeId, Rigid3d> fixed_before;
  for (KeyframeId id : config.fixed_keyframes) fixed_before[id] = s.map.keyframe(id).world_from_left;
  double error_before = 0.0;
  for (KeyframeId id : config.free_keyframes) {
    error_before += PoseError(s.map.keyframe(id).world_from_left, s.true_world_from_left[id.value]);
  }

  const LocalBaSummary summary = RunLocalBundleAdjustment(config, LocalBaOptions(), &s.map);
  ASSERT_TRUE(summary.success);
  EXPECT_GT(summary.observations, 10000);
  double error_after = 0.0, worst_rotation_deg = 0.0;
  for (KeyframeId id : config.free_keyframes) {
    const Rigid3d& estimate = s.map.keyframe(id).world_from_left;
    error_after += PoseError(estimate, s.true_world_from_left[id.value]);
    worst_rotation_deg = std::max(
        worst_rotation_deg,
        RotationAngle(
            (estimate.rotation.inverse() * s.true_world_from_left[id.value].rotation).toRotationMatrix()) *
            180.0 / M_PI);
  }
  EXPECT_GT(error_before / 10.0, 0.02);
  EXPECT_LT(error_after / 10.0, 0.002);  // measured 0.5 mm from 58 mm; bound 4x that
  EXPECT_LT(worst_rotation_deg, 0.03);   // measured 0.009 deg
  for (const auto& [id, before] : fixed_before) {
    EXPECT_EQ(s.map.keyframe(id).world_from_left.translation, before.translation);  // fixed means fixed
  }
  // Sigma recovers the 0.5 px noise (x 1.18 for a 2-D norm's median, x 1.4826 in Eq. 3.27).
  EXPECT_GT(summary.sigma_px, 0.6);
  EXPECT_LT(summary.sigma_px, 1.1);
  EXPECT_LT(summary.final_rms_px, summary.initial_rms_px);

  // Outlier removal: every remaining observation of a window point that we made an outlier is
  // gone; at most 1 % of the good ones went with them.
  int outliers_in_window = 0, outliers_kept = 0, good_removed_bound = 0;
  for (MapPointId id : config.points) {
    if (!s.map.HasPoint(id)) continue;
    for (const Observation& o : s.map.point(id).observations) {
      if (s.outliers.count({id.value, o.keyframe.value, static_cast<int>(o.camera)})) ++outliers_kept;
    }
  }
  for (const auto& t : s.outliers) outliers_in_window += config.points.count(MapPointId(std::get<0>(t)));
  good_removed_bound = summary.observations_removed - (outliers_in_window - outliers_kept);
  EXPECT_GT(outliers_in_window, 300);
  EXPECT_EQ(outliers_kept, 0);
  EXPECT_LT(good_removed_bound, summary.observations / 100);
}

// A point moved behind the newest keyframe's cameras cannot be linearized there: those
// observations stay out of the problem, the rest of the window still converges, and the
// point's observations are removed afterwards (beyond k wherever it is seen from).
TEST(LocalBa, PointBehindACameraIsLeftOutAndRemoved) {
  BaScene s;
  MakeBaScene(&s, /*first_perturbed=*/4, 43);
  const LocalBaConfig config = SelectLocalWindow(s.map, 10);
  const KeyframeId newest = *config.free_keyframes.rbegin();
  MapPointId moved;
  for (MapPointId id : s.map.PointsObservedBy(newest)) {
    if (s.map.point(id).observations.size() >= 6) {
      moved = id;
      break;
    }
  }
  ASSERT_TRUE(s.map.HasPoint(moved));
  // Mirror the point through the newest left camera's image plane: z -> -z in that camera.
  const Rigid3d world_from_left = s.map.keyframe(newest).world_from_left;
  Eigen::Vector3d in_left = world_from_left.Inverse() * s.map.point(moved).position_in_world;
  in_left.z() = -in_left.z();
  s.map.mutable_point(moved).position_in_world = world_from_left * in_left;

  const LocalBaSummary summary = RunLocalBundleAdjustment(config, LocalBaOptions(), &s.map);
  ASSERT_TRUE(summary.success);
  bool seen_from_newest = false;
  if (s.map.HasPoint(moved)) {
    for (const Observation& o : s.map.point(moved).observations) seen_from_newest |= o.keyframe == newest;
  }
  EXPECT_FALSE(seen_from_newest);
  double error_after = 0.0;
  for (KeyframeId id : config.free_keyframes) {
    error_after += PoseError(s.map.keyframe(id).world_from_left, s.true_world_from_left[id.value]);
  }
  EXPECT_LT(error_after / 10.0, 0.002);  // the same bound as the clean window above
}

// Every keyframe pose and point position of `actual` is `expected`'s to the last bit.
void ExpectSameBits(const Map& expected, const Map& actual) {
  for (const auto& [id, kf] : expected.keyframes()) {
    EXPECT_EQ(kf.world_from_left.translation, actual.keyframe(id).world_from_left.translation);
    EXPECT_EQ(kf.world_from_left.rotation.coeffs(), actual.keyframe(id).world_from_left.rotation.coeffs());
  }
  ASSERT_EQ(actual.points().size(), expected.points().size());
  for (const auto& [id, p] : expected.points())
    EXPECT_EQ(p.position_in_world, actual.point(id).position_in_world);
}

TEST(LocalBa, IsDeterministic) {
  BaScene a, b;
  MakeBaScene(&a, 4, 42);
  MakeBaScene(&b, 4, 42);
  RunLocalBundleAdjustment(SelectLocalWindow(a.map, 10), LocalBaOptions(), &a.map);
  RunLocalBundleAdjustment(SelectLocalWindow(b.map, 10), LocalBaOptions(), &b.map);
  ExpectSameBits(a.map, b.map);
}

// The solver's per-term evaluations on 2 or 3 threads: every sum still in term order, so the
// single thread's result to the last bit.
TEST(LocalBa, ThreadsGiveTheSameBytes) {
  BaScene one;
  MakeBaScene(&one, 4, 7);
  const LocalBaSummary serial =
      RunLocalBundleAdjustment(SelectLocalWindow(one.map, 10), LocalBaOptions(), &one.map);
  ASSERT_GE(serial.observations, 3 * 1500);  // enough terms that 3 threads each get a slice
  for (int threads : {2, 3}) {
    BaScene many;
    MakeBaScene(&many, 4, 7);
    const LocalBaSummary parallel =
        RunLocalBundleAdjustment(SelectLocalWindow(many.map, 10), LocalBaOptions(), &many.map, threads);
    EXPECT_EQ(parallel.final_cost, serial.final_cost) << threads;
    EXPECT_EQ(parallel.iterations, serial.iterations) << threads;
    EXPECT_EQ(parallel.observations_removed, serial.observations_removed) << threads;
    SCOPED_TRACE(threads);
    ExpectSameBits(one.map, many.map);
  }
}

// The job the tracker solves beside it (track.local_ba.defer_frames): it reads the map only when
// made, so a map scrambled while it solves (on another thread) and restored before Apply gets
// the in-line BA's bytes.
TEST(LocalBa, JobSolvesOnItsCopyOfTheWindow) {
  BaScene inline_scene, deferred;
  MakeBaScene(&inline_scene, 4, 11);
  MakeBaScene(&deferred, 4, 11);
  const LocalBaSummary expected =
      RunLocalBundleAdjustment(SelectLocalWindow(inline_scene.map, 10), LocalBaOptions(), &inline_scene.map);
  ASSERT_GT(expected.observations_removed, 0);

  LocalBaJob job(SelectLocalWindow(deferred.map, 10), LocalBaOptions(), deferred.map);
  const Map before = deferred.map;
  for (const auto& [id, p] : before.points())
    deferred.map.mutable_point(id).position_in_world = Eigen::Vector3d(1e3, -1e3, 1e3);
  for (const auto& [id, kf] : before.keyframes())
    deferred.map.mutable_keyframe(id).world_from_left = Rigid3d();
  std::thread solver([&job]() { job.Solve(1); });
  solver.join();
  deferred.map = before;
  const LocalBaSummary applied = job.Apply(&deferred.map);

  EXPECT_EQ(applied.final_cost, expected.final_cost);
  EXPECT_EQ(applied.iterations, expected.iterations);
  EXPECT_EQ(applied.observations_removed, expected.observations_removed);
  EXPECT_EQ(applied.points_removed, expected.points_removed);
  ExpectSameBits(inline_scene.map, deferred.map);
}

// Our Levenberg-Marquardt (stereo_ba_solver.h) against Ceres's DENSE_SCHUR, which it
// replicates: the same iterations, the same result up to rounding, with and without
// relative-pose factors (here between consecutive keyframes, from the true poses).
TEST(LocalBa, SchurLmAgreesWithCeresDenseSchur) {
  for (const bool with_factors : {false, true}) {
    BaScene a, b;
    MakeBaScene(&a, 4, 41);
    MakeBaScene(&b, 4, 41);
    LocalBaConfig config = SelectLocalWindow(a.map, 10);
    if (with_factors) {
      const std::vector<KeyframeId> ids(config.free_keyframes.begin(), config.free_keyframes.end());
      for (size_t i = 1; i < ids.size(); ++i) {
        const Rigid3d a_from_b = a.true_world_from_left[ids[i - 1].value].Inverse() * a.true_world_from_left[ids[i].value];
        config.relative_pose_factors.push_back({ids[i - 1], ids[i], a_from_b, SqrtInformationFromSigmas(0.01, 0.005)});
      }
    }
    LocalBaOptions ours, ceres;
    ours.linear_solver = "schur_lm";
    ceres.linear_solver = "dense_schur";
    const LocalBaSummary sa = RunLocalBundleAdjustment(config, ours, &a.map);
    const LocalBaSummary sb = RunLocalBundleAdjustment(config, ceres, &b.map);
    ASSERT_TRUE(sa.success);
    ASSERT_TRUE(sb.success);
    EXPECT_EQ(sa.iterations, sb.iterations);
    EXPECT_EQ(sa.observations_removed, sb.observations_removed);
    EXPECT_EQ(sa.points_removed, sb.points_removed);
    EXPECT_NEAR(sa.final_cost, sb.final_cost, 1e-9 * sb.final_cost);
    double pose_diff = 0.0, point_diff = 0.0;
    for (const auto& [id, kf] : a.map.keyframes())
      pose_diff = std::max(pose_diff, PoseError(kf.world_from_left, b.map.keyframe(id).world_from_left));
    ASSERT_EQ(a.map.points().size(), b.map.points().size());
    for (const auto& [id, p] : a.map.points())
      point_diff = std::max(point_diff, (p.position_in_world - b.map.point(id).position_in_world).norm());
    // What one Levenberg-Marquardt iteration less moves (Ceres with 4 instead of 5 per round):
    // the scale of a real difference in the algorithm, for the bounds below.
    BaScene c;
    MakeBaScene(&c, 4, 41);
    LocalBaOptions fewer = ceres;
    fewer.max_iterations = 4;
    RunLocalBundleAdjustment(config, fewer, &c.map);
    double pose_step = 0.0, point_step = 0.0;
    for (const auto& [id, kf] : c.map.keyframes())
      pose_step = std::max(pose_step, PoseError(kf.world_from_left, b.map.keyframe(id).world_from_left));
    for (const auto& [id, p] : c.map.points()) {
      if (b.map.HasPoint(id))
        point_step = std::max(point_step, (p.position_in_world - b.map.point(id).position_in_world).norm());
    }
    std::cout << "factors " << with_factors << ": ours - Ceres: poses " << pose_diff << " m, points "
              << point_diff << " m; one iteration less: poses " << pose_step << " m, points " << point_step
              << " m\n";
    // Measured: poses 9e-15 m, points 1.3e-6 m (rounding, amplified along the rays of far,
    // weakly constrained points; the analytic-Jacobian change measured 5e-7 m on this scene);
    // one iteration less moves poses by 5e-5 m. Bounds: 1e-9 m and 1e-5 m (8x the points').
    EXPECT_LT(pose_diff, 1e-9);
    EXPECT_LT(point_diff, 1e-5);
    EXPECT_GT(pose_step, 1e3 * pose_diff);
    EXPECT_GT(point_step, 10 * point_diff);
  }
}

// Keyframes without a single map point (a white wall): only relative-pose factors hold them.
// The BA must bring each to the pose the factors measure from the fixed first one, and an
// inverted factor (b_from_a passed as a_from_b) must not.
TEST(LocalBa, RelativePoseFactorsAloneRecoverAChainOfKeyframes) {
  for (const bool inverted : {false, true}) {
    Map map(testing::MakeRig());
    std::mt19937 rng(21);
    const std::vector<Rigid3d> truth = testing::PathPoses(5, 0.4, 0.05);
    std::vector<KeyframeId> k;
    for (size_t i = 0; i < truth.size(); ++i) {
      Keyframe kf;
      kf.world_from_left = i == 0 ? truth[i] : truth[i] * Rigid3d::Exp(testing::RandomTwist(&rng, 0.1, 0.05));
      k.push_back(map.AddKeyframe(kf));
    }
    LocalBaConfig config;
    for (size_t i = 1; i < k.size(); ++i) config.free_keyframes.insert(k[i]);
    // k[0] is in neither set: it enters fixed through the first factor.
    for (size_t i = 1; i < k.size(); ++i) {
      const Rigid3d a_from_b = truth[i - 1].Inverse() * truth[i];
      config.relative_pose_factors.push_back(
          {k[i - 1], k[i], inverted ? a_from_b.Inverse() : a_from_b, SqrtInformationFromSigmas(0.01, 0.005)});
    }
    LocalBaOptions options;
    options.max_iterations = 50;
    const LocalBaSummary summary = RunLocalBundleAdjustment(config, options, &map);
    ASSERT_TRUE(summary.success);
    EXPECT_EQ(summary.relative_pose_factors, 4);
    EXPECT_EQ(summary.fixed_keyframes, 1);
    EXPECT_GT(summary.initial_factor_cost, 1.0);
    double worst = 0.0;
    for (size_t i = 0; i < k.size(); ++i) {
      worst = std::max(worst, PoseError(map.keyframe(k[i]).world_from_left, truth[i]));
    }
    if (inverted) {
      EXPECT_GT(worst, 0.1);  // the chain bends the other way: decimetres off
    } else {
      EXPECT_LT(worst, 1e-6);  // a consistent chain is met exactly
      EXPECT_LT(summary.final_factor_cost, 1e-10);
    }
  }
}

}  // namespace
}  // namespace vismap::frontend
