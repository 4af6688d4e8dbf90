// Procedural textures of the synthetic building and their filtered lookup: each wall, the
// floor and the ceiling is one bitmap with a mip pyramid (box-filtered 2x2, so that texel
// centres stay exact), sampled trilinearly with a level chosen from the pixel's footprint
// (Williams, "Pyramidal parametrics", SIGGRAPH 1983) so corners do not flicker.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace vismap::synth {

// Deterministic random numbers (splitmix64): the same on every platform and library.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t Next();
  double Uniform() { return static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  int Int(int lo, int hi) { return lo + static_cast<int>(Next() % static_cast<uint64_t>(hi - lo + 1)); }
  double Gaussian();  // Box-Muller

 private:
  uint64_t state_;
};
uint64_t Mix64(uint64_t x);

class TexturePyramid {
 public:
  TexturePyramid() = default;
  // level0: CV_8UC1, columns along u, rows along v; texel: metres per texel.
  TexturePyramid(const cv::Mat& level0, double texel);
  // Filtered value at (u, v) [m] for a footprint [m] (the larger side of a pixel's footprint).
  float Sample(double u, double v, double footprint) const;
  double texel() const { return texel_; }
  const cv::Mat& level0() const { return levels_.front(); }

 private:
  // Raw views of the levels (cv::Mat copies share their buffers, so copies stay valid).
  struct Level {
    const uint8_t* data;
    size_t step;
    int max_x, max_y;
    float inv_texel;  // texels per metre
  };
  float Bilinear(const Level& level, float u, float v) const;
  std::vector<cv::Mat> levels_;
  std::vector<Level> views_;
  double texel_ = 0.005;
  float log2_inv_texel_ = 0;
};

// What covers a stretch of wall.
enum class WallStyle { kRich, kBrick, kWeak, kWhite };
const char* WallStyleName(WallStyle style);

// A checkerboard whose inner corners the renderer must draw where the geometry says.
struct MarkerCorner {
  int wall = 0;
  double u = 0.0, v = 0.0;  // texture metres (v down from the ceiling)
};

struct WallTextureRequest {
  double length = 0.0;              // [m]
  double height = 2.8;              // [m]
  std::vector<WallStyle> style_per_half_metre;  // style of each 0.5 m stretch along u
  bool markers = false;             // place checkerboard markers (recorded in *markers)
  int wall_index = 0;
};

TexturePyramid MakeWallTexture(const WallTextureRequest& request, double texel, Rng* rng,
                               std::vector<MarkerCorner>* markers);
// Floor tiles over [x0, x0 + width] x [y0, y0 + depth]; u = x - x0, v = y - y0.
TexturePyramid MakeFloorTexture(double width, double depth, double texel, Rng* rng);
// Ceiling tiles and light panels, same mapping as the floor.
TexturePyramid MakeCeilingTexture(double width, double depth, double texel, Rng* rng);

// Piecewise-linear log2 (exact at powers of two, continuous): enough to pick a mip level.
inline float FastLog2(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, 4);
  const float exponent = static_cast<float>(static_cast<int>((bits >> 23) & 255) - 127);
  bits = (bits & 0x7FFFFF) | 0x3F800000;
  float mantissa;
  std::memcpy(&mantissa, &bits, 4);
  return exponent + (mantissa - 1.0f);
}

inline float TexturePyramid::Bilinear(const Level& m, float u, float v) const {
  const float x = u * m.inv_texel - 0.5f, y = v * m.inv_texel - 0.5f;
  // floor() without a libm call (baseline x86-64 has no SSE4.1 round): coordinates > -4096.
  int x0 = static_cast<int>(x + 4096.0f) - 4096, y0 = static_cast<int>(y + 4096.0f) - 4096;
  const float ax = x - static_cast<float>(x0), ay = y - static_cast<float>(y0);
  int x1 = x0 + 1, y1 = y0 + 1;
  x0 = std::clamp(x0, 0, m.max_x);
  x1 = std::clamp(x1, 0, m.max_x);
  y0 = std::clamp(y0, 0, m.max_y);
  y1 = std::clamp(y1, 0, m.max_y);
  const uint8_t* r0 = m.data + static_cast<size_t>(y0) * m.step;
  const uint8_t* r1 = m.data + static_cast<size_t>(y1) * m.step;
  const float top = r0[x0] + ax * (r0[x1] - r0[x0]);
  const float bottom = r1[x0] + ax * (r1[x1] - r1[x0]);
  return top + ay * (bottom - top);
}

inline float TexturePyramid::Sample(double u, double v, double footprint) const {
  const float level = FastLog2(static_cast<float>(std::max(footprint, 1e-9))) + log2_inv_texel_;
  const float fu = static_cast<float>(u), fv = static_cast<float>(v);
  if (level <= 0.0f) return Bilinear(views_[0], fu, fv);
  const int last = static_cast<int>(views_.size()) - 1;
  const int l0 = static_cast<int>(level);
  if (l0 >= last) return Bilinear(views_[last], fu, fv);
  const float t = level - l0;
  const float a = Bilinear(views_[l0], fu, fv), b = Bilinear(views_[l0 + 1], fu, fv);
  return a + t * (b - a);
}

}  // namespace vismap::synth
