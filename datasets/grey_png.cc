#include "datasets/grey_png.h"

#include <libdeflate.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace vismap::datasets {

int PaethPredictor(int a, int b, int c) {
  // stb_image's formulation (comparisons against 3c - a - b, conditional moves, a shorter
  // chain through `a` than the specification's three distances): equal to the specification's
  // for every triple (datasets_grey_png_test.cc), 10 % faster on the renderings' rows.
  const int thresh = c * 3 - (a + b);
  const int lo = a < b ? a : b;
  const int hi = a < b ? b : a;
  const int t0 = (hi <= thresh) ? lo : c;
  return (thresh <= lo) ? hi : t0;
}

namespace {

constexpr unsigned char kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
constexpr size_t kMaxRawBytes = size_t{1} << 28;  // larger images go to libpng and its limits

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

bool IsChunk(const unsigned char* type, const char* name) { return std::memcmp(type, name, 4) == 0; }

// Chunks that carry no pixel information libpng's grey output would apply.
bool Harmless(const unsigned char* type) {
  for (const char* name : {"tEXt", "zTXt", "iTXt", "tIME", "pHYs"})
    if (IsChunk(type, name)) return true;
  return false;
}

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// Undoes one row's filter (PNG §9.2-9.4, one byte a pixel): `up` is the previous output row
// (zeros above the first), `dst` gets the pixels. False for an unknown filter type.
bool UnfilterRow(int filter, const unsigned char* src, const unsigned char* up, unsigned char* dst,
                 size_t n) {
  switch (filter) {
    case 0:
      std::memcpy(dst, src, n);
      return true;
    case 1: {  // Sub
      unsigned char left = 0;
      for (size_t x = 0; x < n; ++x) left = dst[x] = static_cast<unsigned char>(src[x] + left);
      return true;
    }
    case 2:  // Up
      for (size_t x = 0; x < n; ++x) dst[x] = static_cast<unsigned char>(src[x] + up[x]);
      return true;
    case 3: {  // Average
      unsigned left = 0;
      for (size_t x = 0; x < n; ++x)
        left = dst[x] = static_cast<unsigned char>(src[x] + ((left + up[x]) >> 1));
      return true;
    }
    case 4: {  // Paeth: the neighbour (left a, up b, upper-left c) nearest to a + b - c
      int a = 0, c = 0;
      for (size_t x = 0; x < n; ++x) {
        const int b = up[x];
        a = dst[x] = static_cast<unsigned char>(src[x] + PaethPredictor(a, b, c));
        c = b;
      }
      return true;
    }
    default:
      return false;
  }
}

}  // namespace

bool DecodeSimpleGreyPng(const std::string& bytes, cv::Mat* out) {
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t size = bytes.size();
  if (size < 8 || std::memcmp(data, kSignature, 8) != 0) return false;
  uint32_t width = 0, height = 0;
  bool have_header = false, ended = false;
  thread_local std::vector<unsigned char> compressed;  // the IDAT chunks joined; reused
  compressed.clear();
  for (size_t pos = 8; pos + 12 <= size;) {
    const uint32_t length = BigEndian32(data + pos);
    if (length > size - pos - 12) return false;
    const unsigned char* type = data + pos + 4;
    const unsigned char* body = type + 4;
    if (libdeflate_crc32(0, type, length + 4) != BigEndian32(body + length)) return false;
    if (!have_header) {
      // IHDR: width, height, bit depth 8, colour type 0 (grey), deflate, filter method 0, no interlace.
      if (!IsChunk(type, "IHDR") || length != 13) return false;
      width = BigEndian32(body);
      height = BigEndian32(body + 4);
      if (width == 0 || height == 0 || width > (1u << 30) || height > (1u << 30)) return false;
      if (body[8] != 8 || body[9] != 0 || body[10] != 0 || body[11] != 0 || body[12] != 0) return false;
      have_header = true;
    } else if (IsChunk(type, "IDAT")) {
      compressed.insert(compressed.end(), body, body + length);
    } else if (IsChunk(type, "IEND")) {
      ended = true;
      break;
    } else if (!Harmless(type)) {
      return false;
    }
    pos += 12 + size_t{length};
  }
  if (!ended || compressed.empty()) return false;
  const size_t row_bytes = size_t{width} + 1;  // the filter type byte, then the pixels
  if (row_bytes * height > kMaxRawBytes) return false;
  const size_t raw_bytes = row_bytes * height;
  thread_local std::vector<unsigned char> raw;
  raw.resize(raw_bytes);
  thread_local std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> decompressor(
      libdeflate_alloc_decompressor());
  if (!decompressor) return false;
  size_t used = 0, produced = 0;
  if (libdeflate_zlib_decompress_ex(decompressor.get(), compressed.data(), compressed.size(), raw.data(),
                                    raw_bytes, &used, &produced) != LIBDEFLATE_SUCCESS ||
      used != compressed.size() || produced != raw_bytes)
    return false;
  cv::Mat image(static_cast<int>(height), static_cast<int>(width), CV_8UC1);
  const std::vector<unsigned char> zeros(width, 0);
  for (uint32_t y = 0; y < height; ++y) {
    const unsigned char* row = raw.data() + y * row_bytes;
    const unsigned char* up = y == 0 ? zeros.data() : image.ptr<unsigned char>(static_cast<int>(y) - 1);
    if (!UnfilterRow(row[0], row + 1, up, image.ptr<unsigned char>(static_cast<int>(y)), width)) return false;
  }
  *out = image;
  return true;
}

}  // namespace vismap::datasets
