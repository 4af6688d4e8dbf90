#include "pipeline/frontend/small_blurry_image.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace vismap::frontend {

bool SmallBlurryImageOptions::Check(std::string* error) const {
  if (width < 8 || height < 8) {
    *error = "small blurry image: width and height must be >= 8";
    return false;
  }
  if (!(blur_sigma_px > 0.0) || max_iterations < 1) {
    *error = "small blurry image: blur_sigma_px > 0 and max_iterations >= 1";
    return false;
  }
  return true;
}

SmallBlurryImage::SmallBlurryImage(const cv::Mat& grey, const SmallBlurryImageOptions& options) {
  cv::Mat small;
  cv::resize(grey, small, cv::Size(options.width, options.height), 0, 0, cv::INTER_AREA);
  small.convertTo(small, CV_32F);
  cv::GaussianBlur(small, image_, cv::Size(0, 0), options.blur_sigma_px, options.blur_sigma_px,
                   cv::BORDER_REFLECT);
  cv::Scalar mean, stddev;
  cv::meanStdDev(image_, mean, stddev);
  image_ -= mean[0];
  stddev_ = stddev[0];
  scale_x_ = static_cast<double>(grey.cols) / options.width;
  scale_y_ = static_cast<double>(grey.rows) / options.height;
}

namespace {

// Bilinear sample; false outside [0, w-1] x [0, h-1].
bool Sample(const cv::Mat& img, double x, double y, float* value) {
  if (!(x >= 0.0 && y >= 0.0 && x <= img.cols - 1.0 && y <= img.rows - 1.0)) return false;
  const int x0 = std::min(static_cast<int>(x), img.cols - 2),
            y0 = std::min(static_cast<int>(y), img.rows - 2);
  const float ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y0 + 1);
  *value = (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]);
  return true;
}

void Gradients(const cv::Mat& img, cv::Mat* gx, cv::Mat* gy) {
  cv::Sobel(img, *gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(img, *gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
}

struct WarpParams {
  double tx, ty, theta;
};

Eigen::Vector2d Warp(const WarpParams& p, double x, double y, const Eigen::Vector2d& c) {
  const double cs = std::cos(p.theta), sn = std::sin(p.theta);
  const double dx = x - c.x(), dy = y - c.y();
  return {cs * dx - sn * dy + c.x() + p.tx, sn * dx + cs * dy + c.y() + p.ty};
}

// Sum of squared intensity differences over the reference pixels that warp inside the image.
double Rms(const cv::Mat& ref, const cv::Mat& cur, const WarpParams& p, const Eigen::Vector2d& c) {
  double sum = 0.0;
  int n = 0;
  for (int y = 1; y < ref.rows - 1; ++y) {
    for (int x = 1; x < ref.cols - 1; ++x) {
      const Eigen::Vector2d w = Warp(p, x, y, c);
      float v;
      if (!Sample(cur, w.x(), w.y(), &v)) continue;
      const double e = v - ref.at<float>(y, x);
      sum += e * e;
      ++n;
    }
  }
  return n > 0 ? std::sqrt(sum / n) : 1e300;
}

}  // namespace

Se2Alignment AlignSmallBlurryImages(const SmallBlurryImage& reference, const SmallBlurryImage& current,
                                    int max_iterations) {
  Se2Alignment out;
  const cv::Mat& ref = reference.image();
  const cv::Mat& cur = current.image();
  if (ref.empty() || ref.size() != cur.size() || reference.stddev() < 1e-3 || current.stddev() < 1e-3)
    return out;
  cv::Mat ref_gx, ref_gy, cur_gx, cur_gy;
  Gradients(ref, &ref_gx, &ref_gy);
  Gradients(cur, &cur_gx, &cur_gy);
  const Eigen::Vector2d c(0.5 * (ref.cols - 1), 0.5 * (ref.rows - 1));
  WarpParams p{0.0, 0.0, 0.0};
  out.rms_before = Rms(ref, cur, p, c);
  for (int it = 0; it < max_iterations; ++it) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    const double cs = std::cos(p.theta), sn = std::sin(p.theta);
    for (int y = 1; y < ref.rows - 1; ++y) {
      for (int x = 1; x < ref.cols - 1; ++x) {
        const Eigen::Vector2d w = Warp(p, x, y, c);
        float v, gxc, gyc;
        if (!Sample(cur, w.x(), w.y(), &v) || !Sample(cur_gx, w.x(), w.y(), &gxc) ||
            !Sample(cur_gy, w.x(), w.y(), &gyc)) {
          continue;
        }
        // ESM: average the current image's gradient at W(x) with the reference gradient
        // carried into current-image axes (grad_ref R^T), both equal at the solution.
        const double rgx = ref_gx.at<float>(y, x), rgy = ref_gy.at<float>(y, x);
        const Eigen::RowVector2d grad(0.5 * (gxc + cs * rgx - sn * rgy), 0.5 * (gyc + sn * rgx + cs * rgy));
        const double dx = x - c.x(), dy = y - c.y();
        Eigen::Matrix<double, 2, 3> dw;
        dw << 1.0, 0.0, -sn * dx - cs * dy, 0.0, 1.0, cs * dx - sn * dy;
        const Eigen::RowVector3d j = grad * dw;
        const double e = v - ref.at<float>(y, x);
        h += j.transpose() * j;
        g += j.transpose() * e;
      }
    }
    const Eigen::Vector3d step = h.ldlt().solve(-g);
    if (!step.allFinite()) break;
    p.tx += step(0);
    p.ty += step(1);
    p.theta += step(2);
    out.iterations = it + 1;
    if (step.head<2>().norm() < 1e-3 && std::abs(step(2)) < 1e-4) break;
  }
  out.rms_after = Rms(ref, cur, p, c);
  out.ok = std::isfinite(p.tx + p.ty + p.theta) && out.rms_after < out.rms_before;
  if (out.ok) {
    out.tx = p.tx;
    out.ty = p.ty;
    out.theta = p.theta;
  }
  return out;
}

Eigen::Matrix3d RotationFromAlignment(const Se2Alignment& a, const SmallBlurryImage& reference,
                                      const PinholeCamera& camera) {
  if (!a.ok) return Eigen::Matrix3d::Identity();
  const cv::Mat& ref = reference.image();
  const Eigen::Vector2d c(0.5 * (ref.cols - 1), 0.5 * (ref.rows - 1));
  const WarpParams p{a.tx, a.ty, a.theta};
  const double sx = reference.scale_x(), sy = reference.scale_y();
  auto bearing = [&](const Eigen::Vector2d& full_px) {
    return Eigen::Vector3d((full_px.x() - camera.cx) / camera.fx, (full_px.y() - camera.cy) / camera.fy, 1.0)
        .normalized();
  };
  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j) {
      const Eigen::Vector2d small_ref = c + Eigen::Vector2d(i * ref.cols / 4.0, j * ref.rows / 4.0);
      const Eigen::Vector2d small_cur = Warp(p, small_ref.x(), small_ref.y(), c);
      // Small pixel centres map to full-resolution pixel centres: u = (s + 0.5) * scale - 0.5.
      const Eigen::Vector2d full_ref((small_ref.x() + 0.5) * sx - 0.5, (small_ref.y() + 0.5) * sy - 0.5);
      const Eigen::Vector2d full_cur((small_cur.x() + 0.5) * sx - 0.5, (small_cur.y() + 0.5) * sy - 0.5);
      cross += bearing(full_cur) * bearing(full_ref).transpose();
    }
  }
  // Kabsch: R = argmax trace(R^T sum b_cur b_ref^T) over rotations.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

}  // namespace vismap::frontend
