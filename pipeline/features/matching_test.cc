#include "pipeline/features/matching.h"

#include <random>

#include <gtest/gtest.h>

#include "pipeline/core/errors.h"

namespace vismap::features {
namespace {

// n random unit rows of `dims` columns.
cv::Mat RandomDescriptors(int n, int dims, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, 1.f);
  cv::Mat d(n, dims, CV_32F);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < dims; ++k) d.at<float>(i, k) = g(rng);
    cv::normalize(d.row(i), d.row(i));
  }
  return d;
}

// A permuted, slightly noisy copy: row perm[i] of the result is row i of `d` plus noise.
cv::Mat PermutedNoisyCopy(const cv::Mat& d, const std::vector<int>& perm, float noise, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, noise);
  cv::Mat out(d.rows, d.cols, CV_32F);
  for (int i = 0; i < d.rows; ++i) {
    for (int k = 0; k < d.cols; ++k) out.at<float>(perm[i], k) = d.at<float>(i, k) + g(rng);
    cv::normalize(out.row(perm[i]), out.row(perm[i]));
  }
  return out;
}

std::vector<int> Permutation(int n, uint32_t seed) {
  std::vector<int> perm(n);
  for (int i = 0; i < n; ++i) perm[i] = i;
  std::mt19937 rng(seed);
  std::shuffle(perm.begin(), perm.end(), rng);
  return perm;
}

TEST(Matching, BruteForceAndFlannRecoverAKnownPermutation) {
  const cv::Mat a = RandomDescriptors(500, 64, 1);
  const std::vector<int> perm = Permutation(500, 2);
  const cv::Mat b = PermutedNoisyCopy(a, perm, 0.02f, 3);
  for (MatcherType type : {MatcherType::kBruteForce, MatcherType::kKdForest, MatcherType::kFlann}) {
    MatchOptions opt;
    opt.matcher = type;
    const std::vector<DescriptorMatch> m = MatchDescriptors(a, b, opt);
    int correct = 0;
    for (const DescriptorMatch& x : m) correct += perm[x.query] == x.train;
    // Random 64-d unit vectors are far apart (distance ~1.4) next to noise 0.16: exact
    // matching recovers all; the kd-trees with 64 checks find >= 96 % (approximate search:
    // a missed true neighbour drops the match through the ratio or mutual check).
    if (type == MatcherType::kBruteForce) {
      EXPECT_EQ(correct, 500);
      EXPECT_EQ(m.size(), 500u);
    } else {
      EXPECT_GE(correct, 480);
      EXPECT_EQ(correct, static_cast<int>(m.size()));  // mutual + ratio: no wrong match survives
    }
  }
}

TEST(Matching, KdForestIsDeterministicAndExactWithEnoughChecks) {
  const cv::Mat a = RandomDescriptors(300, 64, 5);
  const cv::Mat b = RandomDescriptors(400, 64, 6);
  MatchOptions opt;
  opt.ratio = 1.0;
  opt.mutual = false;
  const std::vector<DescriptorMatch> first = MatchDescriptors(a, b, opt);
  const std::vector<DescriptorMatch> second = MatchDescriptors(a, b, opt);
  ASSERT_EQ(first.size(), second.size());
  for (size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(first[i].train, second[i].train);
    EXPECT_EQ(first[i].distance, second[i].distance);
  }
  // With as many checks as points the search compares everything: the exact neighbours.
  opt.flann_checks = 400;
  MatchOptions exact = opt;
  exact.matcher = MatcherType::kBruteForce;
  const std::vector<DescriptorMatch> full = MatchDescriptors(a, b, opt);
  const std::vector<DescriptorMatch> reference = MatchDescriptors(a, b, exact);
  ASSERT_EQ(full.size(), reference.size());
  for (size_t i = 0; i < full.size(); ++i) EXPECT_EQ(full[i].train, reference[i].train) << i;
}

TEST(Matching, RatioMutualAndLaplacianFilters) {
  // Query 0 has two equally near train rows (ratio fails); query 1 matches train 2 but
  // train 2's nearest query is 2 (mutual fails); query 3 matches train 3 only if the signs agree.
  cv::Mat train = (cv::Mat_<float>(4, 2) << 1, 0, -1, 0, 0, 1, 0, -1);
  cv::Mat query = (cv::Mat_<float>(4, 2) << 0, 0.01f, 0.3f, 0.7f, 0, 0.95f, 0.05f, -1);
  MatchOptions opt;
  opt.matcher = MatcherType::kBruteForce;
  opt.ratio = 0.8;
  std::vector<DescriptorMatch> m = MatchDescriptors(query, train, opt);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].query, 2);
  EXPECT_EQ(m[0].train, 2);
  EXPECT_EQ(m[1].query, 3);
  EXPECT_EQ(m[1].train, 3);
  EXPECT_NEAR(m[1].distance, std::hypot(0.05, 0.0), 1e-6);
  // Opposite Laplacian signs for query 3 / train 3: it must not match train 3.
  const std::vector<int8_t> q_lap = {1, 1, 1, -1}, t_lap = {1, 1, 1, 1};
  m = MatchDescriptors(query, train, opt, &q_lap, &t_lap);
  for (const DescriptorMatch& x : m) EXPECT_NE(x.query, 3);
  opt.mutual = false;
  opt.ratio = 1.0;
  m = MatchDescriptors(query, train, opt);
  EXPECT_EQ(m.size(), 4u);  // no filter left: every query gets its nearest
}

TEST(Matching, KnnIsSortedAndHandlesSmallSets) {
  const cv::Mat a = RandomDescriptors(3, 8, 4);
  MatchOptions opt;
  opt.matcher = MatcherType::kBruteForce;
  const DescriptorIndex index(a, opt);
  const std::vector<Neighbor> nn = index.Knn(a.ptr<float>(1), 5);
  ASSERT_EQ(nn.size(), 3u);
  EXPECT_EQ(nn[0].index, 1);
  EXPECT_FLOAT_EQ(nn[0].distance, 0.f);
  EXPECT_LE(nn[1].distance, nn[2].distance);
  EXPECT_TRUE(MatchDescriptors(cv::Mat(), a, opt).empty());
  EXPECT_THROW(MatchDescriptors(RandomDescriptors(2, 4, 1), a, opt), InputError);
  EXPECT_THROW(MatchDescriptors(cv::Mat(2, 8, CV_64F, cv::Scalar(0)), a, opt), InputError);
}

}  // namespace
}  // namespace vismap::features
