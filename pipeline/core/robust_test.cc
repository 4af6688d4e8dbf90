#include "pipeline/core/robust.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace vismap {
namespace {

TEST(Robust, TukeyWeightAndCost) {
  EXPECT_DOUBLE_EQ(TukeyWeight(0.0, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(TukeyWeight(1.0, 2.0), 0.75 * 0.75);
  EXPECT_DOUBLE_EQ(TukeyWeight(2.5, 2.0), 0.0);
  EXPECT_DOUBLE_EQ(TukeyCost(5.0, 2.0), 4.0 / 6.0);
  // rho'(x) / x equals the weight (numerically).
  const double x = 0.7, k = 2.0, h = 1e-6;
  const double psi = (TukeyCost(x + h, k) - TukeyCost(x - h, k)) / (2 * h);
  EXPECT_NEAR(psi / x, TukeyWeight(x, k), 1e-6);
}

TEST(Robust, HuberWeight) {
  EXPECT_DOUBLE_EQ(HuberWeight(0.5, 1.345), 1.0);
  EXPECT_DOUBLE_EQ(HuberWeight(-2.69, 1.345), 0.5);
}

TEST(Robust, MedianOddEven) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);
}

// Eq. 3.27 on Gaussian 1-D residuals recovers sigma; 20 % gross outliers barely move it.
TEST(Robust, RobustSigmaRecoversGaussianScale) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 2.0);
  std::vector<double> r;
  for (int i = 0; i < 20000; ++i) r.push_back(std::abs(n(rng)));
  EXPECT_NEAR(RobustSigma(r, 1), 2.0, 0.05);
  for (int i = 0; i < 4000; ++i) r[i] = 1000.0;
  EXPECT_NEAR(RobustSigma(r, 1), 2.0 * 1.32, 0.6);  // median shifts with 20 % outliers but stays bounded
  EXPECT_DOUBLE_EQ(RobustSigma({1.0}, 1), 0.0);
}

}  // namespace
}  // namespace vismap
