// Feature benchmarks on a 640x480 textured image, single thread (`make bench`):
// SURF detect + describe (~1,000 keypoints), Harris + 8x8 patches, 1,000 x 1,000 matching
// (our seeded kd-forest, the FLANN library, brute force; 4 trees, 64 checks).
#include <benchmark/benchmark.h>

#include <array>
#include <opencv2/core.hpp>

#include "pipeline/features/corners.h"
#include "pipeline/features/frame_features.h"
#include "pipeline/features/matching.h"
#include "pipeline/features/patch.h"
#include "pipeline/features/surf.h"
#include "pipeline/features/test_images.h"

namespace vf = vismap::features;

namespace {

const cv::Mat& Image() {
  static const cv::Mat image = vf::TexturedTestImage(640, 480, 42);
  return image;
}

// The threshold that gives about 1,000 SURF keypoints on the benchmark image.
vf::SurfOptions BenchSurfOptions() {
  vf::SurfOptions opt;
  opt.hessian_threshold = 1590;  // measured: 1,005 keypoints (1,003 at 75 before the OpenCV convention)
  return opt;
}

void BM_SurfDetect(benchmark::State& state) {
  const vf::IntegralImage ii(Image());
  size_t n = 0;
  for (auto _ : state) n = vf::DetectSurf(ii, BenchSurfOptions()).size();
  state.counters["keypoints"] = static_cast<double>(n);
}
BENCHMARK(BM_SurfDetect)->Unit(benchmark::kMillisecond);

// The papers' geometry (features.surf.geometry = "papers") at the former threshold 75 x 15.5.
void BM_SurfDetectPapers(benchmark::State& state) {
  const vf::IntegralImage ii(Image());
  vf::SurfOptions opt;
  opt.geometry = vf::SurfGeometry::kPapers;
  opt.hessian_threshold = 75 * 15.5;  // measured: 1,003 keypoints, the former code's at 75
  size_t n = 0;
  for (auto _ : state) n = vf::DetectSurf(ii, opt).size();
  state.counters["keypoints"] = static_cast<double>(n);
}
BENCHMARK(BM_SurfDetectPapers)->Unit(benchmark::kMillisecond);

void BM_SurfDetectDescribe(benchmark::State& state) {
  cv::setNumThreads(1);
  size_t n = 0;
  for (auto _ : state) n = vf::DetectAndDescribeSurf(Image(), BenchSurfOptions()).keypoints.size();
  state.counters["keypoints"] = static_cast<double>(n);
}
BENCHMARK(BM_SurfDetectDescribe)->Unit(benchmark::kMillisecond);

void BM_SurfUprightDetectDescribe(benchmark::State& state) {
  vf::SurfOptions opt = BenchSurfOptions();
  opt.upright = true;
  size_t n = 0;
  for (auto _ : state) n = vf::DetectAndDescribeSurf(Image(), opt).keypoints.size();
  state.counters["keypoints"] = static_cast<double>(n);
}
BENCHMARK(BM_SurfUprightDetectDescribe)->Unit(benchmark::kMillisecond);

// SURF descriptors of FAST corners at scale 2 x 2^level, as the tracker describes a keyframe's
// corners (features.corner_surf_scale / map_points.surf_scale 2.0), one thread.
void BM_CornerSurfDescribe(benchmark::State& state) {
  cv::setNumThreads(1);
  const std::vector<vf::Corner> corners = vf::DetectCorners(Image(), vf::CornerOptions());
  vf::IntegralImage ii(Image());
  for (auto _ : state) {
    std::vector<vf::SurfKeypoint> keypoints = vf::CornerSurfKeypoints(corners, 2.0);
    benchmark::DoNotOptimize(vf::DescribeSurf(ii, &keypoints, vf::SurfOptions()).data);
  }
  state.counters["corners"] = static_cast<double>(corners.size());
}
BENCHMARK(BM_CornerSurfDescribe)->Unit(benchmark::kMillisecond);

// The same descriptors (the same bits) with the Haar responses read from maps made in the loop:
// one map a size that level 0 and 1 read (sizes 4, 8 and 16), as DescribeCornersWithSurf.
void BM_CornerSurfDescribeWithMaps(benchmark::State& state) {
  cv::setNumThreads(1);
  const std::vector<vf::Corner> corners = vf::DetectCorners(Image(), vf::CornerOptions());
  vf::IntegralImage ii(Image());
  std::array<vf::HaarResponseMap, 3> maps;
  for (auto _ : state) {
    vf::HaarResponseMaps set;
    for (int k = 0; k < 3; ++k) {
      maps[k].Reset(ii, 4 << k);
      set.by_half_size[2 << k] = &maps[k];
    }
    std::vector<vf::SurfKeypoint> keypoints = vf::CornerSurfKeypoints(corners, 2.0);
    benchmark::DoNotOptimize(vf::DescribeSurf(ii, &keypoints, vf::SurfOptions(), &set).data);
  }
  state.counters["corners"] = static_cast<double>(corners.size());
}
BENCHMARK(BM_CornerSurfDescribeWithMaps)->Unit(benchmark::kMillisecond);

// One Haar response map of size 4 over the 640x480 test image.
void BM_HaarResponseMap(benchmark::State& state) {
  vf::IntegralImage ii(Image());
  vf::HaarResponseMap map;
  for (auto _ : state) {
    map.Reset(ii, 4);
    benchmark::DoNotOptimize(map.data());
  }
}
BENCHMARK(BM_HaarResponseMap)->Unit(benchmark::kMicrosecond);

void HarrisOrFastWithPatches(benchmark::State& state, vf::CornerDetector detector) {
  cv::setNumThreads(1);
  vf::CornerOptions opt;
  opt.detector = detector;
  size_t n = 0;
  for (auto _ : state) {
    const vf::ImagePyramid pyramid = vf::BuildPyramid(Image(), opt.pyramid_levels);
    const std::vector<vf::Corner> corners = vf::DetectCorners(pyramid, opt);
    std::vector<vf::Patch> patches(corners.size());
    for (size_t i = 0; i < corners.size(); ++i)
      vf::ExtractPatch(pyramid.levels[corners[i].level], corners[i].level_x, corners[i].level_y, 8,
                       &patches[i]);
    n = corners.size();
    benchmark::DoNotOptimize(patches.data());
  }
  state.counters["corners"] = static_cast<double>(n);
}
void BM_HarrisPatches(benchmark::State& state) {
  HarrisOrFastWithPatches(state, vf::CornerDetector::kHarris);
}
void BM_FastPatches(benchmark::State& state) { HarrisOrFastWithPatches(state, vf::CornerDetector::kFast); }
BENCHMARK(BM_HarrisPatches)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastPatches)->Unit(benchmark::kMillisecond);

// 1,000 x 1,000 SURF descriptors of two overlapping crops, ratio + mutual + Laplacian.
// Besides the time: recall1 = the fraction of queries whose nearest neighbour (same
// Laplacian sign, no ratio or mutual filter) is brute force's, and same_matches = the
// fraction of brute force's filtered matches the matcher returns too.
struct MatchSets {
  vf::SurfFeatures a, b;
  std::vector<int8_t> la, lb;
};
const MatchSets& Sets() {
  static const MatchSets sets = [] {
    MatchSets s;
    vf::SurfOptions opt = BenchSurfOptions();
    opt.max_keypoints = 1000;
    s.a = vf::DetectAndDescribeSurf(Image()(cv::Rect(0, 0, 600, 480)).clone(), opt);
    s.b = vf::DetectAndDescribeSurf(Image()(cv::Rect(40, 0, 600, 480)).clone(), opt);
    for (const auto& k : s.a.keypoints) s.la.push_back(k.laplacian);
    for (const auto& k : s.b.keypoints) s.lb.push_back(k.laplacian);
    return s;
  }();
  return sets;
}

// Fraction of `reference` (query, train) pairs found in `found`.
double Agreement(const std::vector<vf::DescriptorMatch>& found,
                 const std::vector<vf::DescriptorMatch>& reference) {
  std::vector<int> train_of(Sets().a.descriptors.rows, -1);
  for (const vf::DescriptorMatch& m : found) train_of[m.query] = m.train;
  size_t same = 0;
  for (const vf::DescriptorMatch& m : reference) same += train_of[m.query] == m.train;
  return reference.empty() ? 1.0 : static_cast<double>(same) / reference.size();
}

void Matching(benchmark::State& state, vf::MatcherType type) {
  const MatchSets& s = Sets();
  vf::MatchOptions mo;
  mo.matcher = type;
  if (state.range(0) > 0) mo.flann_checks = static_cast<int>(state.range(0));
  size_t n = 0;
  for (auto _ : state) n = vf::MatchDescriptors(s.a.descriptors, s.b.descriptors, mo, &s.la, &s.lb).size();
  state.counters["query"] = s.a.descriptors.rows;
  state.counters["train"] = s.b.descriptors.rows;
  state.counters["matches"] = static_cast<double>(n);
  vf::MatchOptions exact = mo;
  exact.matcher = vf::MatcherType::kBruteForce;
  state.counters["same_matches"] =
      Agreement(vf::MatchDescriptors(s.a.descriptors, s.b.descriptors, mo, &s.la, &s.lb),
                vf::MatchDescriptors(s.a.descriptors, s.b.descriptors, exact, &s.la, &s.lb));
  vf::MatchOptions nearest = mo;
  nearest.ratio = 1.0;
  nearest.mutual = false;
  exact = nearest;
  exact.matcher = vf::MatcherType::kBruteForce;
  state.counters["recall1"] =
      Agreement(vf::MatchDescriptors(s.a.descriptors, s.b.descriptors, nearest, &s.la, &s.lb),
                vf::MatchDescriptors(s.a.descriptors, s.b.descriptors, exact, &s.la, &s.lb));
}
void BM_MatchKdForest(benchmark::State& state) { Matching(state, vf::MatcherType::kKdForest); }
void BM_MatchFlann(benchmark::State& state) { Matching(state, vf::MatcherType::kFlann); }
void BM_MatchBruteForce(benchmark::State& state) { Matching(state, vf::MatcherType::kBruteForce); }
// Argument: checks (0 = the default, 64); the other values show the recall/time trade-off.
BENCHMARK(BM_MatchKdForest)->Arg(0)->Arg(32)->Arg(48)->Arg(96)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MatchFlann)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MatchBruteForce)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
