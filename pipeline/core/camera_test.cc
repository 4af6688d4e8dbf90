#include "pipeline/core/camera.h"

#include <gtest/gtest.h>

namespace vismap {
namespace {

PinholeCamera SvsLeft() {
  PinholeCamera c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 669.0;
  c.cx = 323.0;
  c.cy = 238.0;
  c.kc = {-0.294, 0.135, 0.0016, 0.0012, 0.0};
  return c;
}

TEST(Camera, DistortionMatchesBouguetFormula) {
  const PinholeCamera c = SvsLeft();
  const double x = 0.2, y = -0.1, r2 = x * x + y * y;
  const double radial = 1 + c.kc[0] * r2 + c.kc[1] * r2 * r2;
  const double xd = x * radial + 2 * c.kc[2] * x * y + c.kc[3] * (r2 + 2 * x * x);
  const double yd = y * radial + c.kc[2] * (r2 + 2 * y * y) + 2 * c.kc[3] * x * y;
  const Eigen::Vector2d d = c.Distort({x, y});
  EXPECT_NEAR(d.x(), xd, 1e-15);
  EXPECT_NEAR(d.y(), yd, 1e-15);
}

TEST(Camera, UndistortInvertsDistortAcrossTheImage) {
  const PinholeCamera c = SvsLeft();
  for (int v = 0; v < c.height; v += 40) {
    for (int u = 0; u < c.width; u += 40) {
      const Eigen::Vector2d pixel(u, v);
      const Eigen::Vector2d n = c.PixelToNormalized(pixel);
      const Eigen::Vector2d back = c.Project(Eigen::Vector3d(n.x(), n.y(), 1.0));
      EXPECT_LT((back - pixel).norm(), 1e-6) << u << "," << v;
    }
  }
}

TEST(Camera, ProjectIdealIsPinhole) {
  PinholeCamera c = SvsLeft().Ideal();
  const Eigen::Vector2d p = c.Project({1.0, 0.5, 2.0});
  EXPECT_NEAR(p.x(), 669.0 * 0.5 + 323.0, 1e-12);
  EXPECT_NEAR(p.y(), 669.0 * 0.25 + 238.0, 1e-12);
}

TEST(Camera, CheckRejectsBadFields) {
  PinholeCamera c = SvsLeft();
  std::string error;
  EXPECT_TRUE(c.Check(&error));
  c.fx = 0;
  EXPECT_FALSE(c.Check(&error));
  EXPECT_NE(error.find("focal"), std::string::npos);
}

}  // namespace
}  // namespace vismap
