#include "pipeline/fusion/odometry_track.h"

#include <cstdio>

#include "pipeline/core/errors.h"

namespace vismap::fusion {

OdometryTrack::OdometryTrack(std::vector<OdometrySample> samples, const StereoCalibration& calibration)
    : samples_(std::move(samples)), calibration_(calibration) {}

Rigid3d OdometryTrack::OdomFromLeft(double t) const {
  VISMAP_CHECK(Covers(t), "odometry does not cover t = " << t);
  return vismap::OdomFromLeft(InterpolateOdometry(samples_, t), calibration_);
}

bool OdometryTrack::LeftFromLeft(double t_a, double t_b, Rigid3d* a_from_b) const {
  if (!Covers(t_a) || !Covers(t_b)) return false;
  *a_from_b = OdomFromLeft(t_a).Inverse() * OdomFromLeft(t_b);
  return true;
}

int CheckOverlap(const OdometryTrack& track, const std::vector<double>& image_times,
                 const std::string& source) {
  if (track.empty()) return 0;
  int covered = 0;
  for (double t : image_times) covered += track.Covers(t);
  if (covered == 0 && !image_times.empty()) {
    char what[256];
    std::snprintf(
        what, sizeof(what),
        "the odometry (%zu samples, t = %.3f..%.3f s) does not overlap the images (t = %.3f..%.3f s)",
        track.size(), track.first_time(), track.last_time(), image_times.front(), image_times.back());
    ThrowInputError(source, 0, what);
  }
  return covered;
}

}  // namespace vismap::fusion
