// A fast decoder for the PNG layout of every image dataset here (the synthetic renderings,
// Rawseeds-style folders, KITTI's grey sequences): 8-bit greyscale, not interlaced, only
// IHDR / IDAT / IEND chunks (and text, time and pHYs ones, which carry no pixels).
//
//   cv::Mat grey;
//   if (!DecodeSimpleGreyPng(bytes, &grey)) { /* decode with libpng, which names the problem */ }
//
// The zlib stream is inflated by libdeflate (about twice zlib's speed) and the rows are
// unfiltered here (PNG specification, §9: None, Sub, Up, Average, Paeth); libpng's simplified
// API took ≈ 4 ms a 640x480 frame, most of it inflate and Paeth rows. Pixels are libpng's
// (tests/datasets_grey_png_test.cc). Anything else — another layout, an unknown chunk, a bad
// CRC, a zlib or Adler-32 error, a size mismatch — returns false and leaves `out` alone, so
// ReadGreyImageFile's libpng path decides and reports as before.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace vismap::datasets {

bool DecodeSimpleGreyPng(const std::string& bytes, cv::Mat* out);

// PNG's Paeth predictor (§9.4) of left a, up b and upper-left c, the specification's ties
// (a, then b, then c); public for its exhaustive test.
int PaethPredictor(int a, int b, int c);

}  // namespace vismap::datasets
