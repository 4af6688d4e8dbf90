// Rotation pre-alignment with small blurry images (thesis §4.2.1; Klein & Murray, "Improving
// the Agility of Keyframe-Based SLAM", ECCV 2008, §4): both frames are subsampled to 40x30,
// blurred with sigma = 0.75 px and made zero-mean; the current one is aligned to the previous
// one over an image-plane rotation and translation (tx, ty, theta) by at most 10 second-order
// (ESM) iterations; the 2-D warp is then turned into the best-fit 3-D camera rotation.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>

#include "pipeline/core/camera.h"

namespace vismap::frontend {

struct SmallBlurryImageOptions {
  int width = 40;
  int height = 30;
  double blur_sigma_px = 0.75;
  int max_iterations = 10;
  bool Check(std::string* error) const;
};

class SmallBlurryImage {
 public:
  SmallBlurryImage() = default;
  SmallBlurryImage(const cv::Mat& grey, const SmallBlurryImageOptions& options);

  bool empty() const { return image_.empty(); }
  const cv::Mat& image() const { return image_; }  // CV_32F, zero mean
  double scale_x() const { return scale_x_; }      // full-resolution pixels per small pixel
  double scale_y() const { return scale_y_; }
  double stddev() const { return stddev_; }  // 0 for a flat (e.g. black) frame

 private:
  cv::Mat image_;
  double scale_x_ = 1.0, scale_y_ = 1.0;
  double stddev_ = 0.0;
};

// The warp W(x) = R(theta) (x - c) + c + t in small-image pixels, c the image centre, with
// current(W(x)) ~ reference(x).
struct Se2Alignment {
  double tx = 0.0, ty = 0.0, theta = 0.0;
  int iterations = 0;
  double rms_before = 0.0, rms_after = 0.0;  // intensity residual at identity and at the result
  bool ok = false;                           // the residual decreased and the warp is finite
};

Se2Alignment AlignSmallBlurryImages(const SmallBlurryImage& reference, const SmallBlurryImage& current,
                                    int max_iterations);

// The camera rotation cur_from_ref (point_in_cur = R point_in_ref for a pure rotation) that
// best maps a few reference bearings onto the bearings the 2-D warp sends them to (Kabsch).
Eigen::Matrix3d RotationFromAlignment(const Se2Alignment& alignment, const SmallBlurryImage& reference,
                                      const PinholeCamera& camera);

}  // namespace vismap::frontend
