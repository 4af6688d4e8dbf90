// Squared Euclidean distance of float descriptors, shared by every matcher.
#pragma once

namespace vismap::features {

// Eight independent partial sums so the compiler can vectorize without -ffast-math (and the
// result does not depend on the build's vector width).
inline float SquaredL2(const float* a, const float* b, int dims) {
  float acc[8] = {0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f};
  int k = 0;
  for (; k + 8 <= dims; k += 8)
    for (int j = 0; j < 8; ++j) {
      const float d = a[k + j] - b[k + j];
      acc[j] += d * d;
    }
  float sum = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
  for (; k < dims; ++k) {
    const float d = a[k] - b[k];
    sum += d * d;
  }
  return sum;
}

}  // namespace vismap::features
