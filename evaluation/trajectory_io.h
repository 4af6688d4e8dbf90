// Reading and writing trajectories in the formats users bring.
//
// | format   | columns                                                    | notes |
// |----------|------------------------------------------------------------|-------|
// | tum      | t tx ty tz qx qy qz qw                                     | 3-D, world_from_body |
// | kitti    | 12 values: row-major 3x4 world_from_cam, one pose a line   | times from a file or a rate |
// | rawseeds | t, x, y, θ [, 9 covariance values]                         | planar; ", " or "," separated |
// | euroc    | timestamp[ns], p xyz, q wxyz [, ...]  (header line allowed) | 3-D |
// | gps      | t, latitude [deg], longitude [deg], altitude [m]          | to a local ENU frame (GeographicLib LocalCartesian) at the first fix |
//
// Every reader rejects: missing or empty files, wrong column counts, NaN/inf, and timestamps
// that do not strictly increase, each with the file and line.
#pragma once

#include <string>

#include "evaluation/trajectory.h"

namespace vismap {

struct TrajectoryReadOptions {
  std::string format;       // one of the table above
  std::string times_path;   // kitti: times.txt (one time a line); empty -> rate_hz
  double rate_hz = 10.0;    // kitti without times
};

Trajectory ReadTrajectory(const std::string& path, const TrajectoryReadOptions& options);
// Throws InputError naming the flag when `format` is unknown.
void CheckTrajectoryFormat(const std::string& format, const std::string& what, bool is_ground_truth);

// TUM lines "t tx ty tz qx qy qz qw" with 9 decimals (atomic write).
void WriteTum(const std::string& path, const Trajectory& trajectory);
std::string FormatTum(const Trajectory& trajectory);

}  // namespace vismap
