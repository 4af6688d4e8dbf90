#include "evaluation/trajectory_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "pipeline/core/errors.h"

namespace vismap {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / ("vismap_traj_" + name)).string();
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::string& path, const std::string& format) {
  try {
    ReadTrajectory(path, {format, "", 10.0});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TrajectoryIo, ReadsEachFormat) {
  const Trajectory tum = ReadTrajectory(Write("a.tum", "1.0 1 2 3 0 0 0 1\n2.0 2 3 4 0 0 0.7071068 0.7071068\n"), {"tum", "", 10.0});
  ASSERT_EQ(tum.size(), 2u);
  EXPECT_FALSE(tum.planar);
  EXPECT_NEAR(tum.samples[1].rotation.toRotationMatrix()(1, 0), 1.0, 1e-6);

  const Trajectory kitti = ReadTrajectory(Write("k.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 5 0 1 0 0 0 0 1 1\n"), {"kitti", "", 10.0});
  EXPECT_DOUBLE_EQ(kitti.samples[1].t, 0.1);
  EXPECT_DOUBLE_EQ(kitti.samples[1].position.x(), 5.0);
  EXPECT_DOUBLE_EQ(kitti.samples[1].position.z(), 1.0);

  // -GROUNDTRUTH.csv style with covariance, and -GT-extended ", " style; headings unwrapped.
  const Trajectory rs = ReadTrajectory(Write("r.csv", "1.0,0,0,3.1,0,0,0,0,0,0,0,0,0\n2.0,1,0,-3.1,0,0,0,0,0,0,0,0,0\n"), {"rawseeds", "", 10.0});
  EXPECT_TRUE(rs.planar);
  EXPECT_NEAR(rs.samples[1].heading, 2 * M_PI - 3.1, 1e-12);
  const Trajectory ext = ReadTrajectory(Write("e.csv", "1.5, 0.1, 0.2, 0.3\n2.5, 0.2, 0.3, 0.4\n"), {"rawseeds", "", 10.0});
  EXPECT_DOUBLE_EQ(ext.samples[1].position.y(), 0.3);

  const Trajectory euroc = ReadTrajectory(
      Write("eu.csv", "#timestamp,p_x,p_y,p_z,q_w,q_x,q_y,q_z\n1403636579758555392,1,2,3,1,0,0,0\n1403636579763555584,1,2,3,1,0,0,0\n"),
      {"euroc", "", 10.0});
  EXPECT_NEAR(euroc.samples[1].t - euroc.samples[0].t, 0.005, 1e-6);
}

// GPS fixes generated from known east/north/up offsets with the WGS84 radii of curvature
// land at those offsets in the local frame (small offsets: the tangent plane is exact to < 1 mm).
TEST(TrajectoryIo, GpsLandsAtKnownLocalOffsets) {
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2 - f);
  const double lat0 = 45.5 * M_PI / 180.0, lon0 = 9.2, alt0 = 120.0;
  const double s = std::sin(lat0);
  const double meridian = a * (1 - e2) / std::pow(1 - e2 * s * s, 1.5);
  const double normal = a / std::sqrt(1 - e2 * s * s);
  const double offsets[][3] = {{0, 0, 0}, {30, 0, 0}, {0, -40, 0}, {25, 35, 2}};
  std::string text;
  char line[200];
  for (int i = 0; i < 4; ++i) {
    const double lat = (lat0 + offsets[i][1] / meridian) * 180.0 / M_PI;
    const double lon = lon0 + offsets[i][0] / (normal * std::cos(lat0)) * 180.0 / M_PI;
    std::snprintf(line, sizeof(line), "%d,%.12f,%.12f,%.4f\n", i, lat, lon, alt0 + offsets[i][2]);
    text += line;
  }
  const Trajectory gps = ReadTrajectory(Write("g.csv", text), {"gps", "", 10.0});
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(gps.samples[i].position.x(), offsets[i][0], 2e-3) << i;  // east
    EXPECT_NEAR(gps.samples[i].position.y(), offsets[i][1], 2e-3) << i;  // north
    EXPECT_NEAR(gps.samples[i].position.z(), offsets[i][2], 2e-3) << i;  // up (curvature: d^2/2R < 0.2 mm)
  }
}

TEST(TrajectoryIo, BadInputNamesFileAndLine) {
  EXPECT_NE(ErrorOf(Write("bad1", "1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n"), "tum").find("bad1:2: timestamps must strictly increase"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("bad2", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n"), "tum").find("bad2:2: expected 8 columns"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("bad3", "1 0 0 0 0 0 0 1\n2 0 inf 0 0 0 0 1\n"), "tum").find("bad3:2: column 3 is not finite"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("bad4", "1 0 0 0 0 0 0 2\n"), "tum").find("bad4:1: quaternion"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("bad5", ""), "rawseeds").find("no data rows"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("bad6", "1,2,3\n"), "rawseeds").find("expected 4 or 13 columns"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("bad7", "1,91,0,0\n"), "gps").find("bad7:1: latitude"), std::string::npos);
  EXPECT_NE(ErrorOf("/no/such/file", "tum").find("/no/such/file: cannot open"), std::string::npos);
  EXPECT_THROW(CheckTrajectoryFormat("csv", "--est-format", false), InputError);
  EXPECT_THROW(CheckTrajectoryFormat("euroc", "--est-format", false), InputError);
  EXPECT_NO_THROW(CheckTrajectoryFormat("euroc", "--gt-format", true));
}

TEST(TrajectoryIo, TumRoundTrip) {
  Trajectory t;
  PoseSample s;
  s.t = 1235603336.303400;
  s.position = {1.5, -2.25, 0.125};
  s.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()));
  t.samples = {s};
  const std::string path = Write("rt.tum", "");
  WriteTum(path, t);
  const Trajectory back = ReadTrajectory(path, {"tum", "", 10.0});
  EXPECT_NEAR(back.samples[0].t, s.t, 1e-6);
  EXPECT_LT((back.samples[0].position - s.position).norm(), 1e-9);
  EXPECT_LT(back.samples[0].rotation.angularDistance(s.rotation), 1e-8);
}

}  // namespace
}  // namespace vismap
