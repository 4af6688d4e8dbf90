#include "evaluation/alignment.h"

#include <Eigen/SVD>
#include <Eigen/LU>

#include "pipeline/core/errors.h"

namespace vismap {

AlignmentMode ParseAlignmentMode(const std::string& name) {
  if (name == "none") return AlignmentMode::kNone;
  if (name == "se2") return AlignmentMode::kSe2;
  if (name == "se3") return AlignmentMode::kSe3;
  if (name == "sim3") return AlignmentMode::kSim3;
  throw InputError("--align: unknown alignment '" + name + "' (expected se2, se3, sim3 or none)");
}

std::string AlignmentModeName(AlignmentMode mode) {
  switch (mode) {
    case AlignmentMode::kNone: return "none";
    case AlignmentMode::kSe2: return "se2";
    case AlignmentMode::kSe3: return "se3";
    case AlignmentMode::kSim3: return "sim3";
  }
  return "?";
}

// Umeyama's closed form in D dimensions; returns (c, R, t).
template <int D>
static void Umeyama(const std::vector<Eigen::Matrix<double, D, 1>>& x, const std::vector<Eigen::Matrix<double, D, 1>>& y,
                    bool with_scale, double* c, Eigen::Matrix<double, D, D>* r, Eigen::Matrix<double, D, 1>* t) {
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;
  const double n = static_cast<double>(x.size());
  Vec mu_x = Vec::Zero(), mu_y = Vec::Zero();
  for (size_t i = 0; i < x.size(); ++i) {
    mu_x += x[i];
    mu_y += y[i];
  }
  mu_x /= n;
  mu_y /= n;
  double sigma_x2 = 0.0;  // Eq. 35
  Mat cov = Mat::Zero();  // Eq. 38
  for (size_t i = 0; i < x.size(); ++i) {
    const Vec dx = x[i] - mu_x;
    sigma_x2 += dx.squaredNorm();
    cov += (y[i] - mu_y) * dx.transpose();
  }
  sigma_x2 /= n;
  cov /= n;
  Eigen::JacobiSVD<Mat> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat s = Mat::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(D - 1, D - 1) = -1.0;  // Eq. 43
  *r = svd.matrixU() * s * svd.matrixV().transpose();  // Eq. 40
  *c = (with_scale && sigma_x2 > 0) ? (svd.singularValues().asDiagonal() * s).trace() / sigma_x2 : 1.0;  // Eq. 42
  *t = mu_y - (*c) * (*r) * mu_x;  // Eq. 41
}

Sim3d AlignPoints(const std::vector<Eigen::Vector3d>& model, const std::vector<Eigen::Vector3d>& data,
                  AlignmentMode mode) {
  VISMAP_CHECK(model.size() == data.size(), "point sets differ in size");
  if (mode == AlignmentMode::kNone) return Sim3d();
  if (model.size() < 3)
    throw InputError("alignment needs at least 3 matched samples, got " + std::to_string(model.size()));
  if (mode == AlignmentMode::kSe2) {
    std::vector<Eigen::Vector2d> x, y;
    for (size_t i = 0; i < model.size(); ++i) {
      x.push_back(model[i].head<2>());
      y.push_back(data[i].head<2>());
    }
    double c;
    Eigen::Matrix2d r;
    Eigen::Vector2d t;
    Umeyama<2>(x, y, false, &c, &r, &t);
    Eigen::Matrix3d r3 = Eigen::Matrix3d::Identity();
    r3.topLeftCorner<2, 2>() = r;
    return Sim3d(1.0, r3, Eigen::Vector3d(t.x(), t.y(), 0.0));
  }
  double c;
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  Umeyama<3>(model, data, mode == AlignmentMode::kSim3, &c, &r, &t);
  return Sim3d(c, r, t);
}

}  // namespace vismap
