#include "evaluation/metrics.h"

#include <cmath>

#include <gtest/gtest.h>

#include "evaluation/evaluate.h"

namespace vismap {
namespace {

TEST(Metrics, StatsUseNMinusOne) {
  const ErrorStats s = ComputeStats({1.0, 2.0, 3.0, 4.0});
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(5.0 / 3.0));
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
}

TEST(Metrics, HistogramCountsEverySample) {
  const Histogram h = ComputeHistogram({0.0, 0.1, 0.5, 0.99, 1.0}, 4);
  ASSERT_EQ(h.counts.size(), 4u);
  EXPECT_EQ(h.counts[0], 2);
  EXPECT_EQ(h.counts[2], 1);
  EXPECT_EQ(h.counts[3], 2);
  EXPECT_DOUBLE_EQ(h.edges.back(), 1.0);
}

// An estimate integrated from the true odometry increments with a constant drift — each
// step 1 % too long and turning 0.2° too much — has a relations RPE equal to that drift.
TEST(Metrics, RelationRpeOfConstantDriftEqualsTheDrift) {
  const double step = 0.13, eps = 0.01, delta = 0.2 * M_PI / 180.0;
  Trajectory gt, est;
  gt.planar = est.planar = true;
  std::vector<Relation> relations;
  Eigen::Vector2d pg(0, 0), pe(0, 0);
  double hg = 0, he = 0;
  for (int k = 0; k < 400; ++k) {
    const double t = 10.0 + 0.2 * k;
    const double turn = 0.05 * std::sin(0.03 * k);
    for (auto [traj, p, h] : {std::tuple{&gt, &pg, &hg}, std::tuple{&est, &pe, &he}}) {
      PoseSample s;
      s.t = t;
      s.position = {p->x(), p->y(), 0.0};
      s.heading = *h;
      s.rotation = HeadingRotation(*h);
      traj->samples.push_back(s);
    }
    relations.push_back({t, t + 0.2, step, 0.0, turn});
    pg += step * Eigen::Vector2d(std::cos(hg), std::sin(hg));
    hg += turn;
    pe += step * (1.0 + eps) * Eigen::Vector2d(std::cos(he), std::sin(he));
    he += turn + delta;
  }
  relations.pop_back();  // the last one ends past the trajectory
  const RelationRpe rpe = ComputeRelationRpe(est, relations, -1e300, 1e300);
  EXPECT_EQ(rpe.pairs, 399);
  EXPECT_NEAR(rpe.trans_rms, eps * step, 1e-9);
  EXPECT_NEAR(rpe.rot_rms_deg, 0.2, 1e-9);
  // The same relations read backwards (t2 < t1, as in the Bicocca file) are skipped by nobody.
  std::vector<Relation> reversed;
  for (const Relation& r : relations) {
    const double c = std::cos(r.dyaw), s = std::sin(r.dyaw);
    reversed.push_back({r.t2, r.t1, -(c * r.dx + s * r.dy), -(-s * r.dx + c * r.dy), -r.dyaw});
  }
  const RelationRpe back = ComputeRelationRpe(est, reversed, -1e300, 1e300);
  EXPECT_EQ(back.pairs, 399);
  EXPECT_NEAR(back.rot_rms_deg, 0.2, 1e-9);
}

// A straight path whose estimate is 2 % too long everywhere: the KITTI per-distance
// translation error is the drift, measured over the devkit's segment (first sample past len).
TEST(Metrics, KittiRpeOfConstantScaleDriftEqualsTheDrift) {
  std::vector<Match> matches;
  for (int i = 0; i <= 400; ++i) {
    Match m;
    m.gt.t = m.est.t = i;
    m.gt.position = {1.0 * i, 0.0, 0.0};
    m.est.position = {1.02 * i, 0.0, 0.0};
    matches.push_back(m);
  }
  const KittiRpe rpe = ComputeKittiRpe(matches, {100.0, 200.0}, 10);
  ASSERT_EQ(rpe.segments.size(), 2u);
  // Segment of 100 m ends at the first sample with dist > 100, i.e. 101 m away.
  EXPECT_NEAR(rpe.segments[0].trans_pct, 2.0 * 101.0 / 100.0, 1e-9);
  EXPECT_NEAR(rpe.segments[1].trans_pct, 2.0 * 201.0 / 200.0, 1e-9);
  EXPECT_EQ(rpe.segments[0].count, 30);  // first frames 0, 10, ..., 290 (299 + 101 > 400 stops)
  EXPECT_NEAR(rpe.rot_deg_per_m, 0.0, 1e-12);
}

}  // namespace
}  // namespace vismap
