#include "datasets/synth/texture.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "pipeline/core/errors.h"

namespace vismap::synth {

uint64_t Mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

uint64_t Rng::Next() {
  state_ += 0x9E3779B97F4A7C15ULL;
  return Mix64(state_);
}

double Rng::Gaussian() {
  const double u1 = std::max(Uniform(), 1e-300), u2 = Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

TexturePyramid::TexturePyramid(const cv::Mat& level0, double texel) : texel_(texel) {
  VISMAP_CHECK(level0.type() == CV_8UC1 && !level0.empty(), "texture must be 8-bit grey");
  levels_.push_back(level0.clone());
  // 2x2 box averages keep texel centres at (i + 0.5) * texel * 2^level.
  while (levels_.back().cols >= 2 && levels_.back().rows >= 2 && levels_.size() < 12) {
    const cv::Mat& prev = levels_.back();
    cv::Mat next;
    cv::Mat even = prev(cv::Rect(0, 0, prev.cols / 2 * 2, prev.rows / 2 * 2));
    cv::resize(even, next, cv::Size(even.cols / 2, even.rows / 2), 0, 0, cv::INTER_AREA);
    levels_.push_back(next);
  }
  for (size_t i = 0; i < levels_.size(); ++i) {
    const cv::Mat& m = levels_[i];
    views_.push_back({m.ptr<uint8_t>(0), m.step[0], m.cols - 1, m.rows - 1,
                      static_cast<float>(1.0 / (texel_ * static_cast<double>(1 << i)))});
  }
  log2_inv_texel_ = static_cast<float>(-std::log2(texel_));
}

const char* WallStyleName(WallStyle style) {
  switch (style) {
    case WallStyle::kRich: return "rich";
    case WallStyle::kBrick: return "brick";
    case WallStyle::kWeak: return "weak";
    case WallStyle::kWhite: return "white";
  }
  return "?";
}

namespace {

// The part of `rect` inside `image` (possibly empty).
cv::Mat Clip(cv::Mat image, cv::Rect rect) {
  rect &= cv::Rect(0, 0, image.cols, image.rows);
  return rect.area() > 0 ? image(rect) : cv::Mat();
}

// Smooth random field of roughly `cell` texels correlation, values in [-1, 1].
cv::Mat NoiseOctave(cv::Size size, double cell, Rng* rng) {
  const int sw = std::max(2, static_cast<int>(size.width / cell) + 2);
  const int sh = std::max(2, static_cast<int>(size.height / cell) + 2);
  cv::Mat small(sh, sw, CV_32F);
  cv::RNG cv_rng(rng->Next());
  cv_rng.fill(small, cv::RNG::UNIFORM, -1.0, 1.0);
  cv::Mat big;
  cv::resize(small, big, size, 0, 0, cv::INTER_CUBIC);
  return big;
}

// Fractal noise: octaves from `coarsest` texels down to 2 texels, amplitude halving.
cv::Mat FractalNoise(cv::Size size, double coarsest, Rng* rng) {
  cv::Mat sum = cv::Mat::zeros(size, CV_32F);
  double amplitude = 1.0, total = 0.0;
  for (double cell = coarsest; cell >= 2.0; cell /= 2.0) {
    sum += amplitude * NoiseOctave(size, cell, rng);
    total += amplitude;
    amplitude *= 0.6;
  }
  return sum / total;
}

std::string RandomWord(Rng* rng, int length) {
  static const char kLetters[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  std::string s;
  for (int i = 0; i < length; ++i) s += kLetters[rng->Int(0, 35)];
  return s;
}

int Grey(Rng* rng, int lo, int hi) { return rng->Int(lo, hi); }

// One poster of a random kind into `roi` (8-bit), framed.
void DrawPoster(cv::Mat roi, double texel, Rng* rng) {
  if (roi.cols < 4 || roi.rows < 4) return;
  const int kind = rng->Int(0, 4);
  const int w = roi.cols, h = roi.rows;
  if (kind == 0) {  // blobs for SURF
    roi.setTo(Grey(rng, 0, 1) ? Grey(rng, 190, 240) : Grey(rng, 20, 70));
    const int n = rng->Int(15, 60);
    for (int i = 0; i < n; ++i) {
      const int r = std::max(2, static_cast<int>(rng->Uniform(0.01, 0.09) / texel));
      cv::circle(roi, cv::Point(rng->Int(0, w - 1), rng->Int(0, h - 1)), r, cv::Scalar(Grey(rng, 0, 255)), cv::FILLED, cv::LINE_AA);
    }
  } else if (kind == 1) {  // Mondrian rectangles: corners
    roi.setTo(Grey(rng, 100, 200));
    const int n = rng->Int(10, 40);
    for (int i = 0; i < n; ++i) {
      const int x = rng->Int(0, w - 1), y = rng->Int(0, h - 1);
      const int rw = rng->Int(w / 12 + 1, w / 3 + 2), rh = rng->Int(h / 12 + 1, h / 3 + 2);
      cv::rectangle(roi, cv::Rect(x, y, rw, rh), cv::Scalar(Grey(rng, 0, 255)), cv::FILLED);
      if (rng->Uniform() < 0.5) cv::rectangle(roi, cv::Rect(x, y, rw, rh), cv::Scalar(10), std::max(1, static_cast<int>(0.006 / texel)));
    }
  } else if (kind == 2) {  // text
    roi.setTo(Grey(rng, 215, 245));
    const double line_h = rng->Uniform(0.03, 0.08) / texel;
    for (double y = line_h * 1.5; y < h - line_h * 0.5; y += line_h * rng->Uniform(1.3, 2.0)) {
      const double scale = line_h / 22.0;
      cv::putText(roi, RandomWord(rng, rng->Int(3, 12)), cv::Point(static_cast<int>(0.03 / texel), static_cast<int>(y)),
                  rng->Int(0, 1) ? cv::FONT_HERSHEY_SIMPLEX : cv::FONT_HERSHEY_DUPLEX, scale,
                  cv::Scalar(Grey(rng, 0, 60)), std::max(1, static_cast<int>(scale * 2)), cv::LINE_AA);
    }
  } else if (kind == 3) {  // thresholded noise: camouflage blobs with sharp corners
    cv::Mat noise = FractalNoise(roi.size(), rng->Uniform(0.04, 0.15) / texel, rng);
    cv::Mat binary;
    cv::threshold(noise, binary, 0.0, 1.0, cv::THRESH_BINARY);
    const int a = Grey(rng, 10, 90), b = Grey(rng, 160, 250);
    binary.convertTo(roi, CV_8U, b - a, a);
  } else {  // photo-like: smooth shading plus shapes
    cv::Mat noise = FractalNoise(roi.size(), rng->Uniform(0.1, 0.3) / texel, rng);
    noise.convertTo(roi, CV_8U, 110, 128);
    const int n = rng->Int(5, 20);
    for (int i = 0; i < n; ++i) {
      std::vector<cv::Point> poly;
      const cv::Point c(rng->Int(0, w - 1), rng->Int(0, h - 1));
      const int sides = rng->Int(3, 6);
      const double radius = rng->Uniform(0.03, 0.15) / texel, phase = rng->Uniform(0, 6.3);
      for (int k = 0; k < sides; ++k)
        poly.emplace_back(c.x + static_cast<int>(radius * std::cos(phase + 6.283 * k / sides)),
                          c.y + static_cast<int>(radius * std::sin(phase + 6.283 * k / sides)));
      cv::fillConvexPoly(roi, poly, cv::Scalar(Grey(rng, 0, 255)), cv::LINE_AA);
    }
  }
  cv::rectangle(roi, cv::Rect(0, 0, w, h), cv::Scalar(Grey(rng, 0, 40)), std::max(1, static_cast<int>(0.012 / texel)));
}

void DrawDoor(cv::Mat wall, int x, double texel, Rng* rng) {
  const int h = wall.rows;
  const int dw = static_cast<int>(0.9 / texel), dh = static_cast<int>(2.1 / texel);
  const int frame = static_cast<int>(0.05 / texel);
  const cv::Rect door(x, h - dh, dw, dh);
  const bool dark = rng->Uniform() < 0.5;
  cv::rectangle(wall, cv::Rect(x - frame, h - dh - frame, dw + 2 * frame, dh + frame), cv::Scalar(dark ? 230 : 40), cv::FILLED);
  cv::rectangle(wall, door, cv::Scalar(dark ? Grey(rng, 50, 100) : Grey(rng, 150, 200)), cv::FILLED);
  if (rng->Uniform() < 0.5) {  // a window in the door
    cv::rectangle(wall, cv::Rect(x + dw / 4, h - dh + dh / 8, dw / 2, dh / 4), cv::Scalar(Grey(rng, 20, 60)), cv::FILLED);
  }
  cv::rectangle(wall, cv::Rect(x + dw - static_cast<int>(0.12 / texel), h - static_cast<int>(1.05 / texel),
                               static_cast<int>(0.08 / texel), static_cast<int>(0.03 / texel)),
                cv::Scalar(dark ? 240 : 20), cv::FILLED);
  // Room sign beside the door.
  const cv::Rect sign(x + dw + 2 * frame, h - static_cast<int>(1.7 / texel), static_cast<int>(0.25 / texel), static_cast<int>(0.12 / texel));
  if (sign.x + sign.width < wall.cols) {
    cv::rectangle(wall, sign, cv::Scalar(240), cv::FILLED);
    cv::rectangle(wall, sign, cv::Scalar(20), 2);
    cv::putText(wall, RandomWord(rng, 3), cv::Point(sign.x + sign.width / 8, sign.y + sign.height * 3 / 4),
                cv::FONT_HERSHEY_SIMPLEX, sign.height / 40.0, cv::Scalar(10), std::max(1, sign.height / 12), cv::LINE_AA);
  }
}

void DrawBrick(cv::Mat roi, double texel, Rng* rng) {
  if (roi.empty()) return;
  const double brick_h = 0.075, brick_w = 0.25, mortar = 0.012;
  roi.setTo(cv::Scalar(Grey(rng, 170, 200)));
  int row = 0;
  for (double y = 0; y < roi.rows * texel; y += brick_h, ++row) {
    const double offset = (row % 2) * brick_w / 2;
    for (double x = -offset; x < roi.cols * texel; x += brick_w) {
      const cv::Rect r(static_cast<int>(x / texel), static_cast<int>(y / texel),
                       static_cast<int>((brick_w - mortar) / texel), static_cast<int>((brick_h - mortar) / texel));
      cv::rectangle(roi, r, cv::Scalar(Grey(rng, 40, 140)), cv::FILLED);
    }
  }
}

// A 3 x 3 checkerboard of `square` texels at (x, y) (texel units, top-left); its 4 inner
// corners are at texel boundaries, so their texture coordinates are exact.
void DrawMarker(cv::Mat wall, int x, int y, int square, int wall_index, double texel,
                std::vector<MarkerCorner>* markers) {
  cv::rectangle(wall, cv::Rect(x - square / 2, y - square / 2, 4 * square, 4 * square), cv::Scalar(255), cv::FILLED);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i)
      wall(cv::Rect(x + i * square, y + j * square, square, square)).setTo((i + j) % 2 ? 240 : 15);
  for (int j = 1; j <= 2; ++j)
    for (int i = 1; i <= 2; ++i) markers->push_back({wall_index, (x + i * square) * texel, (y + j * square) * texel});
}

// Splatter of small dots over a stretch of paint: corners and small blobs everywhere.
void DrawSpeckles(cv::Mat roi, double texel, double per_square_metre, Rng* rng) {
  if (roi.empty()) return;
  const int n = static_cast<int>(per_square_metre * roi.cols * roi.rows * texel * texel);
  for (int i = 0; i < n; ++i) {
    const cv::Point c(rng->Int(0, roi.cols - 1), rng->Int(0, roi.rows - 1));
    const int r = std::max(1, static_cast<int>(rng->Uniform(0.004, 0.02) / texel));
    const int value = rng->Uniform() < 0.5 ? rng->Int(20, 100) : rng->Int(200, 255);
    if (rng->Uniform() < 0.5) cv::circle(roi, c, r, cv::Scalar(value), cv::FILLED, cv::LINE_AA);
    else cv::rectangle(roi, cv::Rect(c.x, c.y, 2 * r, r + rng->Int(0, 2 * r)), cv::Scalar(value), cv::FILLED);
  }
}

}  // namespace

TexturePyramid MakeWallTexture(const WallTextureRequest& request, double texel, Rng* rng,
                               std::vector<MarkerCorner>* markers) {
  const int w = std::max(2, static_cast<int>(std::lround(request.length / texel)));
  const int h = static_cast<int>(std::lround(request.height / texel));
  auto style_at = [&](double u) {
    if (request.style_per_half_metre.empty()) return WallStyle::kRich;
    const size_t i = std::min(request.style_per_half_metre.size() - 1, static_cast<size_t>(std::max(0.0, u / 0.5)));
    return request.style_per_half_metre[i];
  };
  // Paint: per-style contrast of low-frequency, mid-frequency and fine noise.
  const cv::Mat low = FractalNoise(cv::Size(w, h), 0.8 / texel, rng);
  const cv::Mat mid = FractalNoise(cv::Size(w, h), 0.06 / texel, rng);
  const cv::Mat fine = NoiseOctave(cv::Size(w, h), 2.0, rng);
  cv::Mat paint(h, w, CV_8U);
  const double base = rng->Uniform(165, 205);
  for (int x = 0; x < w; ++x) {
    const WallStyle style = style_at(x * texel);
    const double low_amp = style == WallStyle::kRich ? 25 : style == WallStyle::kWeak ? 5 : style == WallStyle::kBrick ? 10 : 0.0;
    const double mid_amp = style == WallStyle::kRich ? 30 : style == WallStyle::kBrick ? 8 : 0.0;
    const double fine_amp = style == WallStyle::kRich ? 10 : style == WallStyle::kWhite ? 1.0 : 2.5;
    const double level = style == WallStyle::kWhite ? 236 : base;
    for (int y = 0; y < h; ++y) {
      const double value = level + low_amp * low.at<float>(y, x) + mid_amp * mid.at<float>(y, x) + fine_amp * fine.at<float>(y, x);
      paint.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(value);
    }
  }
  // Speckles on the rich stretches.
  for (double u = 0; u < request.length; u += 0.5)
    if (style_at(u) == WallStyle::kRich) DrawSpeckles(Clip(paint, cv::Rect(static_cast<int>(u / texel), 0, static_cast<int>(0.5 / texel), h)), texel, 40.0, rng);
  // Items along the wall: brick stretches, posters, doors, signs, markers.
  double next_door = rng->Uniform(1.0, 4.0);
  double next_marker = request.markers ? rng->Uniform(0.3, 1.5) : 1e300;
  for (double u = rng->Uniform(0.1, 0.5); u < request.length - 0.3;) {
    const WallStyle style = style_at(u);
    if (style == WallStyle::kWhite) {
      u += 0.5;
      continue;
    }
    const int x = static_cast<int>(u / texel);
    if (u >= next_door && u + 1.2 < request.length && style != WallStyle::kBrick) {
      DrawDoor(paint, x, texel, rng);
      next_door = u + (style == WallStyle::kWeak ? rng->Uniform(7, 12) : rng->Uniform(5, 10));
      u += 1.3;
      continue;
    }
    if (u >= next_marker && u + 0.5 < request.length && style == WallStyle::kRich) {
      const int square = static_cast<int>(std::lround(rng->Uniform(0.08, 0.12) / texel));
      const int y = static_cast<int>(std::lround(rng->Uniform(1.5, 2.0) / texel));  // from the top
      DrawMarker(paint, x + square, y, square, request.wall_index, texel, markers);
      // A unique label under the board, so that boards differ beyond their corners.
      cv::putText(paint, RandomWord(rng, 4), cv::Point(x + square / 2, y + 4 * square + static_cast<int>(0.05 / texel)),
                  cv::FONT_HERSHEY_SIMPLEX, 0.05 / texel / 22.0, cv::Scalar(15), std::max(1, static_cast<int>(0.006 / texel)), cv::LINE_AA);
      next_marker = u + rng->Uniform(1.2, 2.5);
      u += 0.65;
      continue;
    }
    if (style == WallStyle::kBrick) {
      const double len = std::min(request.length - u, rng->Uniform(1.0, 3.0));
      const int y0 = rng->Uniform() < 0.5 ? 0 : static_cast<int>(h * 0.45);
      DrawBrick(Clip(paint, cv::Rect(x, y0, std::max(1, static_cast<int>(len / texel)), h - y0)), texel, rng);
      u += len + rng->Uniform(0.2, 1.0);
      continue;
    }
    if (style == WallStyle::kWeak) {  // an occasional small sign or extinguisher box
      if (rng->Uniform() < 0.15) {
        const int sw = static_cast<int>(rng->Uniform(0.15, 0.35) / texel), sh = static_cast<int>(rng->Uniform(0.1, 0.3) / texel);
        const int y = static_cast<int>(rng->Uniform(0.9, 1.6) / texel);
        DrawPoster(Clip(paint, cv::Rect(x, y, sw, sh)), texel, rng);
      }
      u += rng->Uniform(1.0, 3.0);
      continue;
    }
    // Rich: posters of several sizes at several heights, dense but not wall to wall.
    const double pw = std::min(request.length - u - 0.05, rng->Uniform(0.25, 1.1));
    const double ph = rng->Uniform(0.35, 1.3);
    const double top = rng->Uniform(0.35, std::max(0.36, request.height - 0.3 - ph - 0.4));
    if (pw > 0.1) DrawPoster(Clip(paint, cv::Rect(x, static_cast<int>(top / texel), static_cast<int>(pw / texel), static_cast<int>(ph / texel))), texel, rng);
    if (rng->Uniform() < 0.7) {  // a second, lower item under it
      const double ph2 = rng->Uniform(0.2, 0.5), pw2 = std::min(pw, rng->Uniform(0.2, 0.6));
      const double top2 = top + ph + rng->Uniform(0.1, 0.3);
      if (top2 + ph2 < request.height - 0.15 && pw2 > 0.1)
        DrawPoster(Clip(paint, cv::Rect(x, static_cast<int>(top2 / texel), static_cast<int>(pw2 / texel), static_cast<int>(ph2 / texel))), texel, rng);
    }
    u += pw + rng->Uniform(0.05, 0.35);
  }
  // Baseboard: a dark band along the floor.
  paint(cv::Rect(0, h - static_cast<int>(0.08 / texel), w, static_cast<int>(0.08 / texel))).setTo(rng->Int(40, 80));
  return TexturePyramid(paint, texel);
}

TexturePyramid MakeFloorTexture(double width, double depth, double texel, Rng* rng) {
  const int w = static_cast<int>(std::ceil(width / texel)), h = static_cast<int>(std::ceil(depth / texel));
  const cv::Mat low = FractalNoise(cv::Size(w, h), 1.0 / texel, rng);
  const cv::Mat fine = NoiseOctave(cv::Size(w, h), 1.5, rng);
  cv::Mat floor(h, w, CV_8U);
  const double tile = 0.5;
  const uint64_t tile_seed = rng->Next();
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double px = x * texel, py = y * texel;
      const int64_t tx = static_cast<int64_t>(std::floor(px / tile)), ty = static_cast<int64_t>(std::floor(py / tile));
      const double shade = 95 + 60 * ((Mix64(tile_seed ^ (tx * 73856093) ^ (ty * 19349663)) >> 40) / 16777216.0);
      const bool grout = px - tx * tile < texel * 1.01 || py - ty * tile < texel * 1.01;
      const double value = (grout ? 45 : shade) + 12 * low.at<float>(y, x) + 10 * fine.at<float>(y, x);
      floor.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(value);
    }
  }
  return TexturePyramid(floor, texel);
}

TexturePyramid MakeCeilingTexture(double width, double depth, double texel, Rng* rng) {
  const int w = static_cast<int>(std::ceil(width / texel)), h = static_cast<int>(std::ceil(depth / texel));
  const cv::Mat fine = NoiseOctave(cv::Size(w, h), 2.0, rng);
  cv::Mat ceiling(h, w, CV_8U);
  const double tile = 0.6;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double px = x * texel, py = y * texel;
      const double fx = px / tile - std::floor(px / tile), fy = py / tile - std::floor(py / tile);
      const bool line = fx < texel / tile * 1.01 || fy < texel / tile * 1.01;
      // Light panels: 1.2 x 0.3 m every 2.4 x 3.0 m.
      const double lx = std::fmod(px, 2.4), ly = std::fmod(py, 3.0);
      const bool light = lx > 0.6 && lx < 1.8 && ly > 1.35 && ly < 1.65;
      const double value = light ? 252 : (line ? 150 : 205) + 5 * fine.at<float>(y, x);
      ceiling.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(value);
    }
  }
  return TexturePyramid(ceiling, texel);
}

}  // namespace vismap::synth
