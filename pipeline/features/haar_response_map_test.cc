// HaarResponseMap (haar_response_map.h): every entry a box inside reads is HaarResponse's
// response, at every size, up to the int16 limit of the largest box.
#include "pipeline/features/haar_response_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <vector>

#include "pipeline/features/surf.h"
#include "pipeline/features/test_images.h"

namespace vismap::features {
namespace {

void ExpectMapIsHaarResponse(const IntegralImage& ii, const HaarResponseMap& map) {
  const int size = map.size(), h = size / 2;
  int checked = 0;
  for (int y = h; y <= ii.height() - h; ++y)
    for (int x = h; x <= ii.width() - h; ++x) {
      float want_dx, want_dy;
      ASSERT_TRUE(HaarResponse(ii, x, y, size, &want_dx, &want_dy));
      int32_t dx, dy;
      map.At(x, y, &dx, &dy);
      ASSERT_EQ(static_cast<float>(dx), want_dx) << "size " << size << " at " << x << ", " << y;
      ASSERT_EQ(static_cast<float>(dy), want_dy) << "size " << size << " at " << x << ", " << y;
      ++checked;
    }
  EXPECT_EQ(checked, (ii.width() - size + 1) * (ii.height() - size + 1));
}

TEST(HaarResponseMap, EveryEntryIsHaarResponseAtEverySize) {
  const cv::Mat image = TexturedTestImage(97, 61, 3);  // odd sizes: the borders' last boxes
  const IntegralImage ii(image);
  HaarResponseMap map;
  for (int size = 2; size <= HaarResponseMap::kMaxSize; size += 2) {
    map.Reset(ii, size);  // the same object each size: reused memory holds nothing stale
    ExpectMapIsHaarResponse(ii, map);
  }
}

TEST(HaarResponseMap, TheLargestBoxOnAFullStepKeepsItsSign) {
  // 0 | 255 columns and rows: the size-16 boxes straddling the step sum 128 x 255 = 32,640 on
  // one side, the largest response int16 holds.
  cv::Mat image(40, 40, CV_8UC1, cv::Scalar(0));
  image(cv::Rect(20, 0, 20, 40)).setTo(255);
  cv::Mat transposed = image.t();
  for (const cv::Mat& grey : {image, transposed}) {
    const IntegralImage ii(grey);
    HaarResponseMap map;
    map.Reset(ii, 16);
    ExpectMapIsHaarResponse(ii, map);
    int32_t dx, dy;
    map.At(20, 20, &dx, &dy);
    EXPECT_EQ(std::max(dx, dy), 32640);
  }
  cv::Mat inverted = 255 - image;  // the negative extreme
  const IntegralImage ii(inverted);
  HaarResponseMap map;
  map.Reset(ii, 16);
  int32_t dx, dy;
  map.At(20, 20, &dx, &dy);
  EXPECT_EQ(dx, -32640);
}

TEST(HaarResponseMap, DescribeSurfRejectsMapsOfAnotherSizeOrImage) {
  const IntegralImage ii(TexturedTestImage(64, 48, 2)), other(TexturedTestImage(48, 64, 2));
  HaarResponseMap map;
  map.Reset(ii, 4);
  std::vector<SurfKeypoint> keypoints(1);
  keypoints[0].x = 32.f;
  keypoints[0].y = 24.f;
  keypoints[0].scale = 2.f;
  HaarResponseMaps wrong_size;
  wrong_size.by_half_size[4] = &map;  // a size-4 map filed as size 8
  EXPECT_THROW(DescribeSurf(ii, &keypoints, SurfOptions(), &wrong_size), std::logic_error);
  HaarResponseMaps right;
  right.by_half_size[2] = &map;
  EXPECT_THROW(DescribeSurf(other, &keypoints, SurfOptions(), &right), std::logic_error);
  EXPECT_EQ(DescribeSurf(ii, &keypoints, SurfOptions(), &right).rows, 1);
}

TEST(HaarResponseMap, RejectsSizesItCannotHold) {
  const IntegralImage ii(TexturedTestImage(32, 32, 1));
  HaarResponseMap map;
  EXPECT_THROW(map.Reset(ii, 3), std::logic_error);
  EXPECT_THROW(map.Reset(ii, 18), std::logic_error);
  EXPECT_THROW(map.Reset(ii, 0), std::logic_error);
}

}  // namespace
}  // namespace vismap::features
