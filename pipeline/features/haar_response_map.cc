#include "pipeline/features/haar_response_map.h"

#include <cstdint>

#include "pipeline/core/errors.h"
#include "pipeline/features/surf_orientation_bin.h"  // VISMAP_AVX2_CLONES

namespace vismap::features {

void HaarResponseMap::Reset(const IntegralImage& integral, int size) {
  VISMAP_CHECK(size >= 2 && size <= kMaxSize && size % 2 == 0,
               "Haar response map size " << size << " is not even in [2, " << kMaxSize << "]");
  size_ = size;
  rows_ = integral.height() + 1;
  stride_ = integral.width() + 1;
  // Readers index entries with int32 (the AVX2 descriptor's gather).
  VISMAP_CHECK(static_cast<int64_t>(rows_) * stride_ < (int64_t{1} << 31),
               "Haar response map of " << stride_ << " x " << rows_ << " entries exceeds int32 indices");
  data_.resize(static_cast<size_t>(rows_) * stride_);  // entries outside the boxes' reach are never read
  FillRows(integral);
}

// Compiled for AVX2 and for any x86-64, the copy picked at load (integer operations: the same values).
VISMAP_AVX2_CLONES
void HaarResponseMap::FillRows(const IntegralImage& integral) {
  const int h = size_ / 2;
  const int width = integral.width(), height = integral.height();
  const size_t table_stride = integral.stride();
  // Box centres x in [h, width - h], y in [h, height - h] (HaarResponse's BoxInside).
  for (int y = h; y <= height - h; ++y) {
    const uint32_t* r0 = integral.data() + static_cast<size_t>(y - h) * table_stride;
    const uint32_t* r1 = r0 + static_cast<size_t>(h) * table_stride;
    const uint32_t* r2 = r1 + static_cast<size_t>(h) * table_stride;
    uint32_t* out = data_.data() + static_cast<size_t>(y) * stride_;
    // HaarSmallInt's modular sums (surf_descriptor.cc), one row at a time: vectorizable.
    for (int x = h; x <= width - h; ++x) {
      const int x0 = x - h, x1 = x, x2 = x + h;
      const uint32_t dx = (r2[x2] - r0[x2]) - 2u * (r2[x1] - r0[x1]) + (r2[x0] - r0[x0]);
      const uint32_t dy = (r2[x2] - r2[x0]) - 2u * (r1[x2] - r1[x0]) + (r0[x2] - r0[x0]);
      out[x] = (dx & 0xffffu) | (dy << 16);
    }
  }
}

}  // namespace vismap::features
