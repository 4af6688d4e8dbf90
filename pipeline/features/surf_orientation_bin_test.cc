#include "pipeline/features/surf_orientation_bin.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>
#include <vector>

namespace vismap::features {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(SurfOrientationBin, PolynomialArctangentIsWithinItsStatedError) {
  double worst = 0.0;
  for (int i = 0; i <= 1000000; ++i) {
    const double x = i / 1e6;
    worst = std::max(worst, std::abs(AtanUnit(x) - std::atan(x)));
  }
  EXPECT_LT(worst, 2.5e-8);  // A&S 4.4.49 states 2e-8; OrientationBin's margin is 8.7e-6 rad
  EXPECT_GT(worst, 1e-10);   // an approximation, measured as one (not std::atan itself)
}

// Random responses of every magnitude SURF produces, then directions on and one float step off
// each of the 73 bin boundaries, the axes and the signed zeros: the same bin as the definition.
TEST(SurfOrientationBin, EqualsTheAtan2fDefinitionEverywhere) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> angle(-3.2f, 3.2f), log_magnitude(-3.f, 7.f);
  int checked = 0;
  for (int i = 0; i < 2000000; ++i) {
    const float a = angle(rng), m = std::pow(10.f, log_magnitude(rng));
    const float dx = m * std::cos(a), dy = m * std::sin(a);
    if (dx == 0.f && dy == 0.f) continue;
    ASSERT_EQ(OrientationBin(dx, dy), ExactOrientationBin(dx, dy)) << dx << " " << dy;
    ++checked;
  }
  EXPECT_GT(checked, 1999000);
  for (int k = 0; k <= kOrientationBins; ++k) {
    const double boundary = k * 2 * kPi / kOrientationBins - kPi;
    for (const float m : {1.f, 37.5f, 12345.f}) {
      const float dx = static_cast<float>(m * std::cos(boundary)),
                  dy = static_cast<float>(m * std::sin(boundary));
      for (const float ex : {std::nextafter(dx, -1e9f), dx, std::nextafter(dx, 1e9f)})
        for (const float ey : {std::nextafter(dy, -1e9f), dy, std::nextafter(dy, 1e9f)}) {
          if (ex == 0.f && ey == 0.f) continue;
          ASSERT_EQ(OrientationBin(ex, ey), ExactOrientationBin(ex, ey))
              << "boundary " << k << ": " << ex << " " << ey;
        }
    }
  }
  for (const float dx : {0.f, -0.f, 1.f, -1.f})
    for (const float dy : {0.f, -0.f, 1.f, -1.f}) {
      if (dx == 0.f && dy == 0.f) continue;
      EXPECT_EQ(OrientationBin(dx, dy), ExactOrientationBin(dx, dy)) << dx << " " << dy;
    }
}

// The batched form against the one-at-a-time one: random responses of every magnitude in
// batches of every length up to the orientation's 109 samples (short ones leave lanes alone), and
// the directions on and next to each boundary, where the batch defers to the definition.
TEST(SurfOrientationBin, BatchGivesEachResponsesBin) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> angle(-3.2f, 3.2f), log_magnitude(-3.f, 7.f);
  std::vector<float> dx, dy;
  for (int i = 0; i < 400000; ++i) {
    const float a = angle(rng), m = std::pow(10.f, log_magnitude(rng));
    const float x = m * std::cos(a), y = m * std::sin(a);
    if (x == 0.f && y == 0.f) continue;
    dx.push_back(x);
    dy.push_back(y);
  }
  for (int k = 0; k <= kOrientationBins; ++k) {
    const double boundary = k * 2 * kPi / kOrientationBins - kPi;
    const float x = static_cast<float>(50.0 * std::cos(boundary));
    const float y = static_cast<float>(50.0 * std::sin(boundary));
    for (const float ex : {std::nextafter(x, -1e9f), x, std::nextafter(x, 1e9f)})
      for (const float ey : {std::nextafter(y, -1e9f), y, std::nextafter(y, 1e9f)}) {
        if (ex == 0.f && ey == 0.f) continue;
        dx.push_back(ex);
        dy.push_back(ey);
      }
  }
  for (const float x : {0.f, -0.f, 1.f, -1.f})
    for (const float y : {0.f, -0.f, 1.f, -1.f}) {
      if (x == 0.f && y == 0.f) continue;
      dx.push_back(x);
      dy.push_back(y);
    }
  // Each batched form (the dispatching one, SSE2's, AVX2's where the CPU has it).
  using Batch = void (*)(const float*, const float*, int, int*);
  std::vector<std::pair<const char*, Batch>> forms = {{"dispatch", OrientationBins},
                                                      {"sse2", OrientationBinsSse2}};
#if defined(VISMAP_AVX2_DISPATCH)
  if (__builtin_cpu_supports("avx2")) forms.emplace_back("avx2", OrientationBinsAvx2);
#endif
  for (const auto& [name, batch] : forms) {
    SCOPED_TRACE(name);
    std::vector<int> bins(dx.size(), -7);
    for (size_t begin = 0, n = 1; begin < dx.size(); begin += n, n = n % 109 + 1) {
      const int count = static_cast<int>(std::min(n, dx.size() - begin));
      batch(&dx[begin], &dy[begin], count, &bins[begin]);
    }
    for (size_t i = 0; i < dx.size(); ++i) {
      ASSERT_EQ(bins[i], OrientationBin(dx[i], dy[i])) << i << ": " << dx[i] << " " << dy[i];
      ASSERT_EQ(bins[i], ExactOrientationBin(dx[i], dy[i])) << i << ": " << dx[i] << " " << dy[i];
    }
  }
}

}  // namespace
}  // namespace vismap::features
