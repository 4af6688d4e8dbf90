// Geometric truth of the renderer (issue 3, "What must be shown"): the checkerboard corners
// whose 3-D positions world.json lists, projected with the written ground-truth poses (TUM)
// and the written calibration, land where the images show them, in both cameras, and stereo
// triangulation recovers them. A wrong focal length, a flipped baseline or a half-pixel shift
// of the principal point must break the same check.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "tests/datasets_synth_fixture.h"

namespace vismap::synth {
namespace {

struct Observation {
  int frame = 0;
  bool right = false;
  Eigen::Vector3d point_in_world;
  Eigen::Vector2d detected;
};

struct Wall2d {
  Eigen::Vector2d a, b;
};

// True when the horizontal segment from `from` to `to` crosses a wall before reaching `to`.
bool Occluded(const std::vector<Wall2d>& walls, const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  const Eigen::Vector2d d = to - from;
  for (const Wall2d& w : walls) {
    const Eigen::Vector2d e = w.b - w.a;
    const double denom = d.x() * e.y() - d.y() * e.x();
    if (std::abs(denom) < 1e-12) continue;
    const Eigen::Vector2d g = w.a - from;
    const double t = (g.x() * e.y() - g.y() * e.x()) / denom;
    const double s = (g.x() * d.y() - g.y() * d.x()) / denom;
    if (t > 1e-6 && t < 1.0 - 1e-4 && s >= 0 && s <= 1) return true;
  }
  return false;
}

Rigid3d CamFromWorld(const Rigid3d& world_from_left, const StereoCalibration& c, bool right) {
  const Rigid3d left_from_world = world_from_left.Inverse();
  return right ? c.right_from_left * left_from_world : left_from_world;
}

// Detects every marker corner that is visible, unoccluded and large enough in the images,
// seeded 1.4 px off its projection so that cornerSubPix has to find the corner itself.
std::vector<Observation> DetectCorners(const Fixture& f) {
  std::vector<Eigen::Vector3d> corners;
  for (const auto& p : f.world["marker_corners_in_world"])
    corners.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  std::vector<Wall2d> walls;
  const Json plan = ReadJsonFile(f.dir + "/floorplan.json");  // named: a range-for over a
  for (const auto& w : plan["walls"])                         // temporary's member dangles
    walls.push_back(
        {{w["x0"].get<double>(), w["y0"].get<double>()}, {w["x1"].get<double>(), w["y1"].get<double>()}});
  const auto poses = ReadTum(f.dataset->extra_files().at("camera_poses_tum"));
  const StereoCalibration& c = f.dataset->calibration();
  std::vector<Observation> observations;
  size_t pose = 0;
  for (const StereoFrameInfo& frame : f.dataset->frames()) {
    while (pose < poses.size() && poses[pose].first < frame.timestamp - 1e-4) ++pose;
    EXPECT_LT(pose, poses.size());
    if (pose >= poses.size()) break;
    EXPECT_NEAR(poses[pose].first, frame.timestamp, 1e-5);
    cv::Mat images[2];
    f.dataset->LoadFrame(frame.index, &images[0], &images[1]);
    for (int side = 0; side < 2; ++side) {
      const PinholeCamera& camera = side ? c.right : c.left;
      const Rigid3d cam_from_world = CamFromWorld(poses[pose].second, c, side == 1);
      const Eigen::Vector3d centre = cam_from_world.Inverse().translation;
      for (size_t m = 0; m + 3 < corners.size(); m += 4) {
        // Corners of one marker are 4 in a row; the square's size in pixels bounds the window.
        double spacing = 1e9;
        Eigen::Vector2d pixels[4];
        bool usable = true;
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector3d p = cam_from_world * corners[m + k];
          if (p.z() < 0.3 || Occluded(walls, centre.head<2>(), corners[m + k].head<2>())) usable = false;
          pixels[k] = camera.Project(p);
          if (!camera.InImage(pixels[k], 15.0)) usable = false;
        }
        if (!usable) continue;
        spacing = std::min({(pixels[0] - pixels[1]).norm(), (pixels[0] - pixels[2]).norm(),
                            (pixels[3] - pixels[1]).norm(), (pixels[3] - pixels[2]).norm()});
        if (spacing < 12.0) continue;
        for (int k = 0; k < 4; ++k) {
          std::vector<cv::Point2f> guess = {
              cv::Point2f(static_cast<float>(pixels[k].x() + 1.0), static_cast<float>(pixels[k].y() - 1.0))};
          cv::cornerSubPix(images[side], guess, cv::Size(5, 5), cv::Size(-1, -1),
                           cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
          Observation o;
          o.frame = frame.index;
          o.right = side == 1;
          o.point_in_world = corners[m + k];
          o.detected = Eigen::Vector2d(guess[0].x, guess[0].y);
          observations.push_back(o);
        }
      }
    }
  }
  return observations;
}

const std::vector<Observation>& Detected() {
  static const std::vector<Observation> observations = DetectCorners(Written());
  return observations;
}

struct ErrorStats {
  double rms = 0, max = 0;
  int n = 0;
};

ErrorStats ReprojectionErrors(const std::vector<Observation>& observations, const StereoCalibration& c) {
  const Fixture& f = Written();
  const auto poses = ReadTum(f.dataset->extra_files().at("camera_poses_tum"));
  ErrorStats s;
  double sum2 = 0;
  for (const Observation& o : observations) {
    const double t = f.dataset->frames()[o.frame].timestamp;
    size_t pose = 0;
    while (poses[pose].first < t - 1e-4) ++pose;
    const Eigen::Vector3d p = CamFromWorld(poses[pose].second, c, o.right) * o.point_in_world;
    const double e = ((o.right ? c.right : c.left).Project(p) - o.detected).norm();
    sum2 += e * e;
    s.max = std::max(s.max, e);
    ++s.n;
  }
  s.rms = std::sqrt(sum2 / std::max(1, s.n));
  return s;
}

// The check of the issue: every corner within 0.5 px, and no systematic offset (RMS 0.25 px).
bool GeometryHolds(const ErrorStats& s) { return s.n > 0 && s.max <= 0.5 && s.rms <= 0.25; }

TEST(SynthGeometry, MarkerCornersLandWhereTheCalibrationSays) {
  const std::vector<Observation>& observations = Detected();
  int right = 0;
  for (const Observation& o : observations) right += o.right;
  std::printf("%zu observations, %d in the right image\n", observations.size(), right);
  ASSERT_GE(static_cast<int>(observations.size()) - right, 40);
  ASSERT_GE(right, 40);
  const ErrorStats s = ReprojectionErrors(observations, Written().dataset->calibration());
  std::printf("marker corners: %d observations, RMS %.3f px, max %.3f px\n", s.n, s.rms, s.max);
  EXPECT_TRUE(GeometryHolds(s)) << "RMS " << s.rms << " max " << s.max;
}

TEST(SynthGeometry, WrongCalibrationFlippedBaselineOrHalfPixelFail) {
  const std::vector<Observation>& observations = Detected();
  const StereoCalibration& good = Written().dataset->calibration();
  StereoCalibration focal = good;
  focal.left.fx *= 1.01;
  focal.left.fy *= 1.01;
  focal.right.fx *= 1.01;
  focal.right.fy *= 1.01;
  StereoCalibration flipped = good;
  flipped.right_from_left.translation = -flipped.right_from_left.translation;
  StereoCalibration half_pixel = good;
  half_pixel.left.cx += 0.5;
  half_pixel.right.cx += 0.5;
  StereoCalibration distortion = good;
  distortion.left.kc = distortion.right.kc = {0, 0, 0, 0, 0};
  for (const auto& [name, calibration] : {std::pair<const char*, StereoCalibration>{"focal +1%", focal},
                                          {"flipped baseline", flipped},
                                          {"half-pixel cx", half_pixel},
                                          {"no distortion", distortion}}) {
    const ErrorStats s = ReprojectionErrors(observations, calibration);
    ASSERT_GE(s.n, 80);
    std::printf("%s: RMS %.3f px, max %.3f px\n", name, s.rms, s.max);
    EXPECT_FALSE(GeometryHolds(s)) << name << ": RMS " << s.rms << " max " << s.max;
  }
}

// Midpoint triangulation of two rays (left frame): origin 0 along a, origin c along b.
Eigen::Vector3d Triangulate(const Eigen::Vector3d& a, const Eigen::Vector3d& c, const Eigen::Vector3d& b) {
  Eigen::Matrix2d m;
  m << a.dot(a), -a.dot(b), a.dot(b), -b.dot(b);
  const Eigen::Vector2d st = m.inverse() * Eigen::Vector2d(a.dot(c), b.dot(c));
  return 0.5 * (st[0] * a + c + st[1] * b);
}

double WorstTriangulationError(const StereoCalibration& c, int* pairs) {
  const Fixture& f = Written();
  const auto poses = ReadTum(f.dataset->extra_files().at("camera_poses_tum"));
  const std::vector<Observation>& observations = Detected();
  const Rigid3d left_from_right = c.right_from_left.Inverse();
  double worst = 0;
  *pairs = 0;
  for (const Observation& l : observations) {
    if (l.right) continue;
    for (const Observation& r : observations) {
      if (!r.right || r.frame != l.frame || r.point_in_world != l.point_in_world) continue;
      const double t = f.dataset->frames()[l.frame].timestamp;
      size_t pose = 0;
      while (poses[pose].first < t - 1e-4) ++pose;
      const Eigen::Vector3d truth = poses[pose].second.Inverse() * l.point_in_world;
      const Eigen::Vector2d nl = c.left.PixelToNormalized(l.detected),
                            nr = c.right.PixelToNormalized(r.detected);
      const Eigen::Vector3d p = Triangulate(Eigen::Vector3d(nl.x(), nl.y(), 1), left_from_right.translation,
                                            left_from_right.rotation * Eigen::Vector3d(nr.x(), nr.y(), 1));
      // Relative error: z^2 / (f b) per pixel of disparity; the 0.25 px per image of the check
      // above is up to 0.5 px of disparity, 2.5 % of z at 4 m (f = 669 px, b = 0.12 m).
      worst = std::max(worst, (p - truth).norm() / truth.z());
      ++*pairs;
    }
  }
  return worst;
}

TEST(SynthGeometry, StereoTriangulationRecoversTheCorners) {
  int pairs = 0;
  const double worst = WorstTriangulationError(Written().dataset->calibration(), &pairs);
  ASSERT_GE(pairs, 30);
  std::printf("triangulation: %d pairs, worst relative error %.4f\n", pairs, worst);
  EXPECT_LT(worst, 0.03);
  StereoCalibration flipped = Written().dataset->calibration();
  flipped.right_from_left.translation = -flipped.right_from_left.translation;
  EXPECT_GT(WorstTriangulationError(flipped, &pairs), 0.5);
}

}  // namespace
}  // namespace vismap::synth
