// SURF's Haar wavelet responses of one box size at every pixel, from the integral image: the
// corner descriptors (a fixed scale a pyramid level, surf_descriptor.cc) read 400 samples at
// that size per corner, ~1,600 corners a 640x480 image, so one pass over the image costs less
// than the samples' own box sums (9 table reads each). Exact: the same integer differences as
// HaarResponse's, so a descriptor read from a map has the same bits.
//
//   HaarResponseMap map;
//   map.Reset(integral, 4);                  // size 4 (corner SURF's level 0 descriptor)
//   int32_t dx, dy;
//   map.At(x, y, &dx, &dy);                  // the box [x - 2, x + 2) x [y - 2, y + 2) inside
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "pipeline/features/integral_image.h"

namespace vismap::features {

class HaarResponseMap {
 public:
  // The largest box whose responses fit in int16: half box 2 (s/2)^2 <= 128 pixels of <= 255.
  static constexpr int kMaxSize = 16;

  // The responses of the even `size` (2..kMaxSize) at every (x, y) whose box lies inside;
  // reuses this object's memory.
  void Reset(const IntegralImage& integral, int size);

  int size() const { return size_; }
  // True when the map was prepared for an integral image of `integral`'s dimensions.
  bool Fits(const IntegralImage& integral) const {
    return rows_ == integral.height() + 1 && stride_ == integral.width() + 1;
  }
  bool empty() const { return size_ == 0; }
  // The responses (right minus left, bottom minus top) of the box centred between pixels at
  // (x, y); the box must lie inside (unchecked: hot path).
  void At(int x, int y, int32_t* dx, int32_t* dy) const {
    const uint32_t packed = data_[static_cast<size_t>(y) * stride_ + x];
    *dx = static_cast<int16_t>(packed & 0xffffu);
    *dy = static_cast<int16_t>(packed >> 16);
  }
  // Packed entry: low 16 bits dx, high 16 bits dy, each int16.
  const uint32_t* data() const { return data_.data(); }
  int stride() const { return stride_; }

 private:
  void FillRows(const IntegralImage& integral);

  int size_ = 0;
  int rows_ = 0;
  int stride_ = 0;
  std::vector<uint32_t> data_;
};

// One map per even size 2..kMaxSize, indexed by half the size (HaarResponseMaps' order).
using HaarResponseMapStorage = std::array<HaarResponseMap, HaarResponseMap::kMaxSize / 2 + 1>;

// The maps a describing call may read, by box size (none: the integral image itself); each made
// from the integral image the call describes on (DescribeSurf checks the size and dimensions).
struct HaarResponseMaps {
  std::array<const HaarResponseMap*, HaarResponseMap::kMaxSize / 2 + 1> by_half_size{};
  // Where the CPU has AVX2, descriptors read their samples four at a time (surf_descriptor.cc);
  // false: the SSE2 form everywhere (the same bits; tests compare the two).
  bool avx2 = true;
  const HaarResponseMap* Find(int size) const {
    return size >= 2 && size <= HaarResponseMap::kMaxSize && size % 2 == 0 ? by_half_size[size / 2] : nullptr;
  }
};

}  // namespace vismap::features
