// Reading dataset images without a second line on stderr (issue 11): PNG files are decoded
// by libpng's simplified API, whose errors and warnings come back as text (OpenCV's PNG codec
// lets libpng print "libpng error: ..." itself); other formats go through cv::imdecode with
// OpenCV's logging silenced. Every failure is one InputError naming the file.
//
//   const cv::Mat grey = ReadGreyImageFile(path);   // CV_8UC1
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace vismap::datasets {

// 8-bit greyscale image; colour images converted as cv::cvtColor(BGR2GRAY) does. InputError
// when the file is missing, truncated, corrupt, not 8-bit or has an alpha channel.
cv::Mat ReadGreyImageFile(const std::string& path);

}  // namespace vismap::datasets
