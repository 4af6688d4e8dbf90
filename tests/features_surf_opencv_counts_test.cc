// SURF's threshold convention is OpenCV's (pipeline/features/surf.h): on img1.png of the
// Oxford affine sets our detector finds the keypoint counts of OpenCV 4.6 contrib's
// cv::xfeatures2d::SURF (4 octaves, not extended, not upright) at the same Hessian thresholds.
// The reference counts are issue 11's, measured with OpenCV, never with this code.
// Measured (docs/features.md): all 16 counts equal OpenCV's exactly. The 1 % tolerance leaves
// room for float rounding on another compiler or CPU (a borderline maximum or two), and
// still fails the former conventions: whole-filter normalization was 58-99 % below,
// per-lobe normalization on the papers' geometry 7-33 % above.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "pipeline/features/surf.h"
#include "tests/test_data.h"

namespace vismap::features {
namespace {

struct Reference {
  const char* set;
  double threshold;
  int layers;
  int opencv_count;
};

constexpr Reference kReferences[] = {
    {"graf", 100, 3, 4805},   {"graf", 400, 3, 2901},   {"graf", 1000, 3, 1885},   {"graf", 400, 2, 2436},
    {"boat", 100, 3, 6737},   {"boat", 400, 3, 4996},   {"boat", 1000, 3, 3550},   {"boat", 400, 2, 4021},
    {"bikes", 100, 3, 5780},  {"bikes", 400, 3, 2647},  {"bikes", 1000, 3, 1296},  {"bikes", 400, 2, 2141},
    {"leuven", 100, 3, 5152}, {"leuven", 400, 3, 2693}, {"leuven", 1000, 3, 1393}, {"leuven", 400, 2, 2147},
};

TEST(SurfOpenCvConvention, OxfordImg1CountsMatchOpenCvAtTheSameThresholds) {
  VISMAP_REAL_DATA(root, "oxford-affine");
  std::string loaded_set;
  IntegralImage ii;
  for (const Reference& ref : kReferences) {
    if (loaded_set != ref.set) {
      const std::string path = root + "/" + ref.set + "/img1.png";
      const cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(grey.empty()) << path;
      ii.Reset(grey);
      loaded_set = ref.set;
    }
    SurfOptions opt;
    opt.hessian_threshold = ref.threshold;
    opt.octaves = 4;
    opt.octave_layers = ref.layers;
    const int count = static_cast<int>(DetectSurf(ii, opt).size());
    EXPECT_LE(std::abs(count - ref.opencv_count), 0.01 * ref.opencv_count)
        << ref.set << " threshold " << ref.threshold << ", " << ref.layers << " layers: " << count
        << " keypoints, OpenCV " << ref.opencv_count;
  }
}

// features.surf.geometry = "papers" is the detector this code had before the OpenCV geometry:
// at 15.5x a threshold it finds exactly what the former code found at that threshold. The
// counts are the former binary's (commit 2f118e6^, `vismap detect --threshold T` at 100 / 400 /
// 1000 with 3 layers, 400 with 2; docs/features.md), not this code's; measured equal.
TEST(SurfPapersGeometry, OxfordImg1CountsAreTheFormerDetectors) {
  VISMAP_REAL_DATA(root, "oxford-affine");
  constexpr Reference kFormer[] = {
      {"graf", 100, 3, 1983},  {"graf", 400, 3, 332},   {"graf", 1000, 3, 6},   {"graf", 400, 2, 270},
      {"boat", 100, 3, 2650},  {"boat", 400, 3, 544},   {"boat", 1000, 3, 63},  {"boat", 400, 2, 453},
      {"bikes", 100, 3, 674},  {"bikes", 400, 3, 39},   {"bikes", 1000, 3, 3},  {"bikes", 400, 2, 30},
      {"leuven", 100, 3, 942}, {"leuven", 400, 3, 105}, {"leuven", 1000, 3, 13}, {"leuven", 400, 2, 76},
  };
  std::string loaded_set;
  IntegralImage ii;
  for (const Reference& ref : kFormer) {
    if (loaded_set != ref.set) {
      const cv::Mat grey = cv::imread(root + "/" + ref.set + "/img1.png", cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(grey.empty()) << ref.set;
      ii.Reset(grey);
      loaded_set = ref.set;
    }
    SurfOptions opt;
    opt.geometry = SurfGeometry::kPapers;
    opt.hessian_threshold = 15.5 * ref.threshold;
    opt.octave_layers = ref.layers;
    EXPECT_EQ(static_cast<int>(DetectSurf(ii, opt).size()), ref.opencv_count)
        << ref.set << " former threshold " << ref.threshold << ", " << ref.layers << " layers";
  }
}

}  // namespace
}  // namespace vismap::features
