// The orientation bin of one weighted Haar response in SURF's orientation assignment (Bay et
// al., CVIU 2008, §4.1; surf_descriptor.cc): the 72 bins of 5 degrees over atan2(dy, dx) + pi.
//
//   int bin = OrientationBin(dx, dy);   // == ExactOrientationBin(dx, dy), not both zero
//
// ExactOrientationBin is the definition (float atan2, as the code always computed it).
// OrientationBin gives the same bin from a polynomial arctangent (Abramowitz & Stegun 4.4.49,
// |error| <= 2e-8 rad on [0, 1]) wherever the angle is farther than kMargin bins (1e-4 bins,
// 8.7e-6 rad: > 30 float ulps of pi, so also beyond atan2f's own error) from a bin boundary,
// and falls back to the definition near one (2 in 10,000 responses of uniform direction; every
// response on an axis): the bins, so the angles and descriptors, are the definition's bit for
// bit. atan2f was a quarter of the corner SURF benchmark's time (12.9 -> 10.2 ms without it).
#pragma once

#include <cmath>

namespace vismap::features {

constexpr int kOrientationBins = 72;

inline int ExactOrientationBin(float dx, float dy) {
  constexpr double kPi = 3.14159265358979323846;
  const double angle = std::atan2(dy, dx) + kPi;  // [0, 2 pi]
  const int bin = static_cast<int>(angle * kOrientationBins / (2 * kPi));
  return bin >= kOrientationBins ? bin - kOrientationBins : bin;
}

// arctan(x) for x in [0, 1] (Abramowitz & Stegun 4.4.49).
inline double AtanUnit(double x) {
  const double x2 = x * x;
  const double p = ((((((((0.0028662257 * x2 - 0.0161657367) * x2 + 0.0429096138) * x2 - 0.0752896400) * x2 +
                        0.1065626393) *
                           x2 -
                       0.1420889944) *
                          x2 +
                      0.1999355085) *
                         x2 -
                     0.3333314528) *
                        x2 +
                    1.0);
  return x * p;
}

inline int OrientationBin(float dx, float dy) {
  constexpr double kPi = 3.14159265358979323846;
  constexpr double kMargin = 1e-4;
  const double ax = std::abs(static_cast<double>(dx)), ay = std::abs(static_cast<double>(dy));
  // Octant reduction: atan2 of the first octant's ratio, then reflected into place.
  double angle = ay > ax ? 0.5 * kPi - AtanUnit(ax / ay) : AtanUnit(ay / ax);
  if (dx < 0.f) angle = kPi - angle;
  if (dy < 0.f) angle = -angle;
  const double t = (angle + kPi) * (kOrientationBins / (2 * kPi));
  const double floor_t = std::floor(t);
  const double frac = t - floor_t;
  // Away from every boundary (0 and 72 included, and the signed zeros on them) t's floor is
  // the definition's bin; near one only the definition decides.
  if (frac > kMargin && frac < 1.0 - kMargin) return static_cast<int>(floor_t);
  return ExactOrientationBin(dx, dy);
}

}  // namespace vismap::features
