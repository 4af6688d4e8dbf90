#include "pipeline/features/test_images.h"

#include <random>

#include <opencv2/imgproc.hpp>

namespace vismap::features {

cv::Mat TexturedTestImage(int width, int height, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  cv::Mat image(height, width, CV_32F, cv::Scalar(0));
  for (double blur : {1.5, 3.0, 7.0}) {
    cv::Mat noise(height, width, CV_32F);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) noise.at<float>(y, x) = unit(rng);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), blur);
    cv::normalize(noise, noise, 0, 1, cv::NORM_MINMAX);
    image += noise;
  }
  cv::normalize(image, image, 0, 255, cv::NORM_MINMAX);
  cv::Mat out;
  image.convertTo(out, CV_8U);
  return out;
}

}  // namespace vismap::features
