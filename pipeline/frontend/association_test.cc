#include "pipeline/frontend/association.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "pipeline/features/descriptor_distance.h"
#include "pipeline/frontend/test_scene.h"

namespace vismap::frontend {
namespace {

constexpr int kDims = 64;

// A coarse pass's search: 600 projected points, 2,000 corners, an 80 px radius; two thirds of
// the points have their corner (a noisy copy of the descriptor) near the projection, and every
// tenth point is a twin of the one before, so that UniqueByFeature decides.
struct SurfScene {
  Map map{testing::MakeRig()};
  std::vector<ProjectedPoint> projected;
  std::vector<Eigen::Vector2d> pixels;
  cv::Mat descriptors;
};

SurfScene MakeSurfScene() {
  SurfScene s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(0.0, 640.0), y(0.0, 480.0), jitter(-3.0, 3.0);
  std::vector<std::vector<float>> rows;
  for (int i = 0; i < 600; ++i) {
    MapPoint p;
    p.descriptor = testing::RandomUnitDescriptor(&rng);
    Eigen::Vector2d at(x(rng), y(rng));
    if (i % 10 == 9) {  // a twin of the point before, projected beside it: both claim its corner
      p.descriptor = s.map.point(s.projected.back().id).descriptor;
      at = s.projected.back().pixel + Eigen::Vector2d(jitter(rng), jitter(rng));
    }
    const MapPointId id = s.map.AddPoint(p);
    s.projected.push_back({id, at});
    if (i % 3 != 0) {
      rows.push_back(testing::Perturbed(p.descriptor, 0.03f, &rng));
      s.pixels.emplace_back(at.x() + jitter(rng), at.y() + jitter(rng));
    }
  }
  while (s.pixels.size() < 2000) {
    rows.push_back(testing::RandomUnitDescriptor(&rng));
    s.pixels.emplace_back(x(rng), y(rng));
  }
  s.descriptors.create(static_cast<int>(rows.size()), kDims, CV_32F);
  for (size_t r = 0; r < rows.size(); ++r)
    std::copy(rows[r].begin(), rows[r].end(), s.descriptors.ptr<float>(static_cast<int>(r)));
  return s;
}

// The definition: every corner within the radius, the nearest (lower index on ties) against the
// bound and the ratio to the second nearest, then one association per corner.
std::vector<Association> Reference(const SurfScene& s, double radius, double max_distance, double ratio,
                                   size_t* claims) {
  std::vector<Association> all;
  for (const ProjectedPoint& pp : s.projected) {
    const std::vector<float>& d = s.map.point(pp.id).descriptor;
    float best2 = std::numeric_limits<float>::infinity(), second2 = best2;
    int best = -1;
    for (int i = 0; i < static_cast<int>(s.pixels.size()); ++i) {
      if ((s.pixels[i] - pp.pixel).norm() > radius) continue;
      const float d2 = features::SquaredL2(s.descriptors.ptr<float>(i), d.data(), kDims);
      if (d2 < best2) {
        second2 = best2;
        best2 = d2;
        best = i;
      } else if (d2 < second2) {
        second2 = d2;
      }
    }
    const double b = std::sqrt(static_cast<double>(best2)), sec = std::sqrt(static_cast<double>(second2));
    if (best < 0 || b > max_distance || (std::isfinite(sec) && b > ratio * sec)) continue;
    all.push_back({pp.id, s.pixels[best], b, best});
  }
  *claims = all.size();
  return UniqueByFeature(all);
}

// PointGrid's queries against the definition: every point within the radius (on it included),
// points and centres outside the image too (border cells hold what lies beyond), each visited once,
// and within one cell in index order.
TEST(PointGrid, NearIsEveryPointWithinTheRadius) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-40.0, 680.0), y(-40.0, 520.0), r(0.0, 120.0);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 3000; ++i) points.emplace_back(x(rng), y(rng));
  for (int i = 0; i < 50; ++i) points.push_back(points[i]);  // duplicates
  points.emplace_back(100.0, 100.0);
  const PointGrid grid(points, 640, 480);
  for (int q = 0; q < 300; ++q) {
    const Eigen::Vector2d centre = q == 0 ? Eigen::Vector2d(100.0, 110.0) : Eigen::Vector2d(x(rng), y(rng));
    const double radius = q == 0 ? 10.0 : r(rng);  // q 0: a point exactly on the circle
    std::vector<int> expected;
    for (int i = 0; i < static_cast<int>(points.size()); ++i)
      if ((points[i] - centre).squaredNorm() <= radius * radius) expected.push_back(i);
    if (q == 0) {
      ASSERT_FALSE(expected.empty());
    }
    EXPECT_EQ(grid.Near(centre, radius), expected) << q;
    std::vector<int> visited;
    grid.ForEachNear(centre, radius, [&](int i) { visited.push_back(i); });
    std::vector<int> sorted = visited;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, expected) << q;
    for (size_t k = 1; k < visited.size(); ++k) {
      const Eigen::Vector2d& a = points[visited[k - 1]];
      const Eigen::Vector2d& b = points[visited[k]];
      auto cell = [](const Eigen::Vector2d& p) {
        return std::make_pair(std::clamp(static_cast<int>(p.y() / 16), 0, 29),
                              std::clamp(static_cast<int>(p.x() / 16), 0, 39));
      };
      if (cell(a) == cell(b)) {
        EXPECT_LT(visited[k - 1], visited[k]) << q;  // index order within a cell
      } else {
        EXPECT_LT(cell(a), cell(b)) << q;  // cells row by row
      }
    }
  }
}

TEST(AssociateBySurf, OnThreadsGivesTheDefinitionsAssociations) {
  const SurfScene s = MakeSurfScene();
  const PointGrid grid(s.pixels, 640, 480);
  size_t claims = 0;
  const std::vector<Association> expected = Reference(s, 80.0, 0.35, 0.8, &claims);
  // Enough of each kind for the comparison to mean something: most planted corners found, and
  // the twins' second claims on them resolved.
  ASSERT_GT(expected.size(), 250u) << expected.size();
  ASSERT_GT(claims, expected.size() + 30) << claims << " claims, " << expected.size() << " kept";
  for (int threads : {1, 2, 3, 8}) {
    const std::vector<Association> got =
        AssociateBySurf(s.map, s.projected, s.pixels, s.descriptors, grid, 80.0, 0.35, 0.8, threads);
    ASSERT_EQ(got.size(), expected.size()) << threads << " threads";
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].id, expected[i].id) << threads << " threads, " << i;
      EXPECT_EQ(got[i].feature, expected[i].feature) << threads << " threads, " << i;
      EXPECT_EQ(got[i].pixel, expected[i].pixel) << threads << " threads, " << i;
      EXPECT_EQ(got[i].score, expected[i].score) << threads << " threads, " << i;
    }
  }
}

}  // namespace
}  // namespace vismap::frontend
