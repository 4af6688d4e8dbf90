// The SURF orientation and descriptor (surf_descriptor.cc, issue 12's faster loops) against the
// straightforward formulation written out here sample by sample (Bay et al., CVIU 2008,
// §4.1-4.2, as the code was before its loops were restructured): angles and descriptors must be
// equal bit for bit, for keypoints inside, across and outside the image border, at every scale
// the tracker and the detector use, upright, standard and extended.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "pipeline/features/surf.h"
#include "pipeline/features/test_images.h"

namespace vismap::features {
namespace {

constexpr double kPi = 3.14159265358979323846;

int EvenHaar(double s, double factor) {
  const int size = 2 * static_cast<int>(std::lround(factor * s / 2.0));
  return size < 2 ? 2 : size;
}

int Centre(double p) { return static_cast<int>(std::floor(p)) + 1; }

float ReferenceOrientation(const IntegralImage& ii, const SurfKeypoint& kp) {
  const double s = kp.scale;
  const int haar = EvenHaar(s, 4.0);
  std::array<float, 72> bin_x{}, bin_y{};
  for (int j = -6; j <= 6; ++j)
    for (int i = -6; i <= 6; ++i) {
      if (i * i + j * j >= 36) continue;
      const float weight = static_cast<float>(std::exp(-(i * i + j * j) / (2.0 * 2.0 * 2.0)));
      float dx, dy;
      if (!HaarResponse(ii, Centre(kp.x + i * s), Centre(kp.y + j * s), haar, &dx, &dy)) continue;
      dx *= weight;
      dy *= weight;
      if (dx == 0.f && dy == 0.f) continue;
      const double angle = std::atan2(dy, dx) + kPi;
      int bin = static_cast<int>(angle * 72 / (2 * kPi));
      if (bin >= 72) bin -= 72;
      bin_x[bin] += dx;
      bin_y[bin] += dy;
    }
  double best_norm = -1.0, best_x = 0.0, best_y = 0.0;
  for (int start = 0; start < 72; ++start) {
    double sx = 0.0, sy = 0.0;
    for (int k = 0; k < 12; ++k) {
      sx += bin_x[(start + k) % 72];
      sy += bin_y[(start + k) % 72];
    }
    if (sx * sx + sy * sy > best_norm) {
      best_norm = sx * sx + sy * sy;
      best_x = sx;
      best_y = sy;
    }
  }
  if (best_norm <= 0.0) return 0.f;
  double degrees = std::atan2(best_y, best_x) * 180.0 / kPi;
  if (degrees < 0.0) degrees += 360.0;
  if (degrees >= 360.0) degrees -= 360.0;
  return static_cast<float>(degrees);
}

std::vector<float> ReferenceDescriptor(const IntegralImage& ii, const SurfKeypoint& kp, bool extended) {
  const double s = kp.scale;
  const int haar = EvenHaar(s, 2.0);
  const double theta = kp.angle * kPi / 180.0;
  const double co = std::cos(theta), si = std::sin(theta);
  const int dims = extended ? 8 : 4;
  float acc[16][8] = {};
  for (int v = 0; v < 20; ++v)
    for (int u = 0; u < 20; ++u) {
      const double du = (u - 9.5) * s, dv = (v - 9.5) * s;
      float gx, gy;
      if (!HaarResponse(ii, Centre(kp.x + co * du - si * dv), Centre(kp.y + si * du + co * dv), haar, &gx,
                        &gy))
        continue;
      const float w =
          static_cast<float>(std::exp(-((u - 9.5) * (u - 9.5) + (v - 9.5) * (v - 9.5)) / (2.0 * 3.3 * 3.3)));
      const float rx = w * static_cast<float>(co * gx + si * gy);
      const float ry = w * static_cast<float>(-si * gx + co * gy);
      float* a = acc[(v / 5) * 4 + (u / 5)];
      if (!extended) {
        a[0] += rx;
        a[1] += std::abs(rx);
        a[2] += ry;
        a[3] += std::abs(ry);
      } else {
        const int ox = ry >= 0.f ? 0 : 2;
        a[ox] += rx;
        a[ox + 1] += std::abs(rx);
        const int oy = rx >= 0.f ? 4 : 6;
        a[oy] += ry;
        a[oy + 1] += std::abs(ry);
      }
    }
  double norm2 = 0.0;
  for (int r = 0; r < 16; ++r)
    for (int k = 0; k < dims; ++k) norm2 += static_cast<double>(acc[r][k]) * acc[r][k];
  const float inv = norm2 > 0.0 ? static_cast<float>(1.0 / std::sqrt(norm2)) : 0.f;
  std::vector<float> out(16 * dims);
  for (int r = 0; r < 16; ++r)
    for (int k = 0; k < dims; ++k) out[r * dims + k] = acc[r][k] * inv;
  return out;
}

// Keypoints at random positions (a band 40 px beyond every border included) and at the scales
// the tracker uses (2 x 2^level) and the detector's (1.2-12 s), fractional positions as corners'.
std::vector<SurfKeypoint> Keypoints(int width, int height, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> x(-40.f, width + 40.f), y(-40.f, height + 40.f), s(1.2f, 12.f);
  std::vector<SurfKeypoint> out;
  for (int i = 0; i < 1200; ++i) {
    SurfKeypoint k;
    k.x = x(rng);
    k.y = y(rng);
    k.scale = i % 3 == 0 ? s(rng) : static_cast<float>(2.0 * (1 << (i % 4)));
    if (i % 5 == 0) k.x = std::floor(k.x) + 0.5f;  // corners of odd pyramid levels sit on half pixels
    out.push_back(k);
  }
  return out;
}

void ExpectBitEqual(const cv::Mat& got, const std::vector<float>& want, size_t row) {
  ASSERT_EQ(static_cast<size_t>(got.cols), want.size());
  EXPECT_EQ(std::memcmp(got.ptr<float>(static_cast<int>(row)), want.data(), want.size() * sizeof(float)), 0)
      << "descriptor " << row;
}

TEST(SurfDescriptorReference, AnglesAndDescriptorsAreTheStraightforwardOnesBitForBit) {
  const cv::Mat image = TexturedTestImage(640, 480, 7);
  const IntegralImage ii(image);
  for (const bool extended : {false, true})
    for (const bool upright : {false, true}) {
      SCOPED_TRACE(testing::Message() << "extended " << extended << " upright " << upright);
      std::vector<SurfKeypoint> keypoints = Keypoints(image.cols, image.rows, 11);
      SurfOptions options;
      options.extended = extended;
      options.upright = upright;
      const cv::Mat got = DescribeSurf(ii, &keypoints, options);
      ASSERT_EQ(got.rows, static_cast<int>(keypoints.size()));
      int nonzero = 0;
      for (size_t i = 0; i < keypoints.size(); ++i) {
        const float angle = upright ? 0.f : ReferenceOrientation(ii, keypoints[i]);
        ASSERT_EQ(std::memcmp(&keypoints[i].angle, &angle, sizeof(float)), 0) << "angle of keypoint " << i;
        ExpectBitEqual(got, ReferenceDescriptor(ii, keypoints[i], extended), i);
        nonzero += cv::norm(got.row(static_cast<int>(i))) > 0.5;
      }
      EXPECT_GT(nonzero, 1000);  // the comparison is of real descriptors, not of zeros
    }
}

// Read from Haar response maps (every size a map holds, 2..16), in the AVX2 form where the CPU
// has it and in the SSE2 form: the same bits as the straightforward formulation.
TEST(SurfDescriptorReference, HaarResponseMapsGiveTheStraightforwardOnesBitForBit) {
  // Flat patches and a patch that varies along x only: orientation samples whose responses are
  // both zero (dropped) or zero in y alone (kept) beside textured ones.
  cv::Mat image = TexturedTestImage(640, 480, 5);
  image(cv::Rect(100, 80, 160, 120)).setTo(90);
  image(cv::Rect(400, 260, 140, 140)).setTo(200);
  for (int x = 300; x < 380; ++x) image(cv::Rect(x, 20, 1, 100)).setTo(x - 200);
  const IntegralImage ii(image);
  HaarResponseMapStorage storage;
  HaarResponseMaps maps;
  for (int half = 1; half <= HaarResponseMap::kMaxSize / 2; ++half) {
    storage[half].Reset(ii, 2 * half);
    maps.by_half_size[half] = &storage[half];
  }
  for (const bool avx2 : {true, false})
    for (const bool extended : {false, true}) {
      SCOPED_TRACE(testing::Message() << "avx2 " << avx2 << " extended " << extended);
      maps.avx2 = avx2;
      std::vector<SurfKeypoint> keypoints = Keypoints(image.cols, image.rows, 13);
      SurfOptions options;
      options.extended = extended;
      const cv::Mat got = DescribeSurf(ii, &keypoints, options, &maps);
      ASSERT_EQ(got.rows, static_cast<int>(keypoints.size()));
      int nonzero = 0;
      for (size_t i = 0; i < keypoints.size(); ++i) {
        const float angle = ReferenceOrientation(ii, keypoints[i]);
        ASSERT_EQ(std::memcmp(&keypoints[i].angle, &angle, sizeof(float)), 0) << "angle of keypoint " << i;
        ExpectBitEqual(got, ReferenceDescriptor(ii, keypoints[i], extended), i);
        nonzero += cv::norm(got.row(static_cast<int>(i))) > 0.5;
      }
      EXPECT_GT(nonzero, 1000);
    }
}

// The detector's own keypoints (the path DetectAndDescribeSurf takes) give the same bits too.
TEST(SurfDescriptorReference, DetectedKeypointsGiveTheStraightforwardDescriptors) {
  const cv::Mat image = TexturedTestImage(320, 240, 3);
  const IntegralImage ii(image);
  SurfOptions options;
  options.hessian_threshold = 800;
  std::vector<SurfKeypoint> keypoints = DetectSurf(ii, options);
  ASSERT_GT(keypoints.size(), 100u);
  const cv::Mat got = DescribeSurf(ii, &keypoints, options);
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const float angle = ReferenceOrientation(ii, keypoints[i]);
    ASSERT_EQ(std::memcmp(&keypoints[i].angle, &angle, sizeof(float)), 0) << "angle of keypoint " << i;
    ExpectBitEqual(got, ReferenceDescriptor(ii, keypoints[i], false), i);
  }
}

}  // namespace
}  // namespace vismap::features
