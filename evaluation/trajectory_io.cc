#include "evaluation/trajectory_io.h"

#include <GeographicLib/LocalCartesian.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/text_table.h"

namespace vismap {

void CheckTrajectoryFormat(const std::string& format, const std::string& what, bool is_ground_truth) {
  static const char* kEst[] = {"tum", "kitti", "rawseeds"};
  static const char* kGt[] = {"rawseeds", "tum", "kitti", "euroc", "gps"};
  std::string list;
  if (is_ground_truth) {
    for (const char* f : kGt) {
      if (format == f) return;
      list += list.empty() ? f : std::string(", ") + f;
    }
  } else {
    for (const char* f : kEst) {
      if (format == f) return;
      list += list.empty() ? f : std::string(", ") + f;
    }
  }
  throw InputError(what + ": unknown format '" + format + "' (expected one of: " + list + ")");
}

static void CheckIncreasing(const TextTable& table, const std::vector<double>& times) {
  for (size_t i = 1; i < times.size(); ++i) {
    if (!(times[i] > times[i - 1])) {
      std::ostringstream what;
      what.precision(17);
      what << "timestamps must strictly increase: " << times[i] << " after " << times[i - 1];
      ThrowInputError(table.source, table.line_numbers[i], what.str());
    }
  }
}

// The same check on a trajectory read row by row from `table` (sample i from row i).
static void CheckIncreasing(const TextTable& table, const Trajectory& trajectory) {
  std::vector<double> times;
  times.reserve(trajectory.size());
  for (const PoseSample& s : trajectory.samples) times.push_back(s.t);
  CheckIncreasing(table, times);
}

// Unwraps a heading sequence so that consecutive values differ by less than π.
static void UnwrapHeadings(std::vector<PoseSample>* samples) {
  for (size_t i = 1; i < samples->size(); ++i) {
    const double prev = (*samples)[i - 1].heading;
    (*samples)[i].heading = prev + WrapAngle((*samples)[i].heading - prev);
  }
}

// A quaternion read from row i; InputError with file:line unless it is of unit length (to 1e-3).
static Eigen::Quaterniond UnitQuaternion(const TextTable& table, size_t i, double w, double x, double y, double z) {
  const Eigen::Quaterniond q(w, x, y, z);
  if (std::abs(q.norm() - 1.0) > 1e-3)
    ThrowInputError(table.source, table.line_numbers[i], "quaternion is not of unit length");
  return q.normalized();
}

// Coordinates beyond 1e9 m and times beyond 1e11 s are no trajectory: they would overflow the
// alignment's sums of squares into inf/NaN metrics. InputError naming the row otherwise.
static void CheckRange(const TextTable& table, size_t i, const PoseSample& s) {
  if (!(std::abs(s.t) <= 1e11))
    ThrowInputError(table.source, table.line_numbers[i], "timestamp out of range (|t| > 1e11 s)");
  if (!(s.position.cwiseAbs().maxCoeff() <= 1e9))
    ThrowInputError(table.source, table.line_numbers[i], "position out of range (|coordinate| > 1e9 m)");
}

static Trajectory ReadTum(const std::string& path) {
  TextTableOptions o;
  o.columns = {8};
  const TextTable table = ReadTextTable(path, o);
  Trajectory traj;
  traj.source = path;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const auto& r = table.rows[i];
    PoseSample s;
    s.t = r[0];
    s.position = {r[1], r[2], r[3]};
    s.rotation = UnitQuaternion(table, i, r[7], r[4], r[5], r[6]);
    CheckRange(table, i, s);
    traj.samples.push_back(s);
  }
  CheckIncreasing(table, traj);
  return traj;
}

static Trajectory ReadKitti(const std::string& path, const TrajectoryReadOptions& options) {
  TextTableOptions o;
  o.columns = {12};
  o.allow_header = false;
  const TextTable table = ReadTextTable(path, o);
  std::vector<double> times;
  if (!options.times_path.empty()) {
    TextTableOptions to;
    to.columns = {1};
    to.allow_header = false;
    const TextTable t = ReadTextTable(options.times_path, to);
    if (t.rows.size() != table.rows.size())
      ThrowInputError(options.times_path, 0, "holds " + std::to_string(t.rows.size()) + " times for " +
                                                 std::to_string(table.rows.size()) + " poses in " + path);
    for (const auto& r : t.rows) times.push_back(r[0]);
    CheckIncreasing(t, times);
  } else {
    if (!(options.rate_hz > 0.0)) throw InputError(path + ": a KITTI trajectory needs a times file or a rate > 0");
    for (size_t i = 0; i < table.rows.size(); ++i) times.push_back(static_cast<double>(i) / options.rate_hz);
  }
  Trajectory traj;
  traj.source = path;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const auto& r = table.rows[i];
    Eigen::Matrix3d rot;
    rot << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
    if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() > 1e-3 || rot.determinant() < 0)
      ThrowInputError(path, table.line_numbers[i], "3x3 part is not a rotation");
    PoseSample s;
    s.t = times[i];
    s.position = {r[3], r[7], r[11]};
    s.rotation = Eigen::Quaterniond(rot).normalized();
    CheckRange(table, i, s);
    traj.samples.push_back(s);
  }
  return traj;
}

static Trajectory ReadRawseeds(const std::string& path) {
  TextTableOptions o;
  o.columns = {4, 13};  // t,x,y,θ  or  -GROUNDTRUTH.csv with the 3x3 covariance
  const TextTable table = ReadTextTable(path, o);
  Trajectory traj;
  traj.source = path;
  traj.planar = true;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const auto& r = table.rows[i];
    PoseSample s;
    s.t = r[0];
    s.position = {r[1], r[2], 0.0};
    s.heading = r[3];
    CheckRange(table, i, s);
    if (!(std::abs(s.heading) <= 1e6)) ThrowInputError(path, table.line_numbers[i], "heading out of range");
    traj.samples.push_back(s);
  }
  CheckIncreasing(table, traj);
  UnwrapHeadings(&traj.samples);
  for (auto& s : traj.samples) s.rotation = HeadingRotation(s.heading);
  return traj;
}

static Trajectory ReadEuroc(const std::string& path) {
  TextTableOptions o;  // state_groundtruth_estimate0/data.csv has 17 columns; accept >= 8
  const TextTable table = ReadTextTable(path, o);
  if (table.rows[0].size() < 8)
    ThrowInputError(path, table.line_numbers[0], "expected at least 8 columns (timestamp, p xyz, q wxyz)");
  Trajectory traj;
  traj.source = path;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const auto& r = table.rows[i];
    PoseSample s;
    s.t = r[0] * 1e-9;  // nanoseconds
    s.position = {r[1], r[2], r[3]};
    s.rotation = UnitQuaternion(table, i, r[4], r[5], r[6], r[7]);
    CheckRange(table, i, s);
    traj.samples.push_back(s);
  }
  CheckIncreasing(table, traj);
  return traj;
}

static Trajectory ReadGps(const std::string& path) {
  TextTableOptions o;
  o.columns = {4};
  const TextTable table = ReadTextTable(path, o);
  Trajectory traj;
  traj.source = path;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const auto& r = table.rows[i];
    if (std::abs(r[1]) > 90.0 || std::abs(r[2]) > 180.0)
      ThrowInputError(path, table.line_numbers[i], "latitude/longitude out of range");
    if (!(std::abs(r[0]) <= 1e11))
      ThrowInputError(path, table.line_numbers[i], "timestamp out of range (|t| > 1e11 s)");
    if (!(std::abs(r[3]) <= 1e7))
      ThrowInputError(path, table.line_numbers[i], "altitude out of range (|h| > 1e7 m)");
  }
  // East-north-up frame tangent at the first fix (GeographicLib's LocalCartesian).
  const GeographicLib::LocalCartesian enu(table.rows[0][1], table.rows[0][2], table.rows[0][3]);
  for (const auto& r : table.rows) {
    PoseSample s;
    s.t = r[0];
    enu.Forward(r[1], r[2], r[3], s.position.x(), s.position.y(), s.position.z());
    traj.samples.push_back(s);
  }
  CheckIncreasing(table, traj);
  return traj;
}

Trajectory ReadTrajectory(const std::string& path, const TrajectoryReadOptions& options) {
  if (options.format == "tum") return ReadTum(path);
  if (options.format == "kitti") return ReadKitti(path, options);
  if (options.format == "rawseeds") return ReadRawseeds(path);
  if (options.format == "euroc") return ReadEuroc(path);
  if (options.format == "gps") return ReadGps(path);
  throw InputError(path + ": unknown trajectory format '" + options.format + "'");
}

std::string FormatTum(const Trajectory& trajectory) {
  std::string out;
  char line[256];
  for (const PoseSample& s : trajectory.samples) {
    const Eigen::Quaterniond& q = s.rotation;
    std::snprintf(line, sizeof(line), "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", s.t, s.position.x(),
                  s.position.y(), s.position.z(), q.x(), q.y(), q.z(), q.w());
    out += line;
  }
  return out;
}

void WriteTum(const std::string& path, const Trajectory& trajectory) { AtomicWriteFile(path, FormatTum(trajectory)); }

}  // namespace vismap
