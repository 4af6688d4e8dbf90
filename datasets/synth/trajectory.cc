#include "datasets/synth/trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/core/errors.h"

namespace vismap::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A path piece: a line (radius 0) or a circular arc.
struct Piece {
  Eigen::Vector2d start;
  double heading = 0;  // at the start
  double length = 0;
  double curvature = 0;  // signed, 1/m
};

Eigen::Vector2d Along(const Piece& p, double s, double* heading) {
  *heading = p.heading + p.curvature * s;
  if (std::abs(p.curvature) < 1e-12)
    return p.start + s * Eigen::Vector2d(std::cos(p.heading), std::sin(p.heading));
  const double r = 1.0 / p.curvature;
  return p.start + r * Eigen::Vector2d(std::sin(*heading) - std::sin(p.heading),
                                       -std::cos(*heading) + std::cos(p.heading));
}

std::vector<Piece> BuildPieces(const MotionOptions& o) {
  std::vector<Eigen::Vector2d> w = o.waypoints;
  VISMAP_CHECK(w.size() >= 2, "a path needs two waypoints");
  const size_t n = w.size();
  const size_t segments = o.closed ? n : n - 1;
  auto dir = [&](size_t i) { return (w[(i + 1) % n] - w[i]).normalized(); };
  // Tangent length of the fillet at each vertex.
  std::vector<double> cut(n, 0.0), turn(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    if (!o.closed && (i == 0 || i == n - 1)) continue;
    const Eigen::Vector2d a = dir((i + n - 1) % n), b = dir(i);
    turn[i] = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    cut[i] = o.corner_radius * std::tan(std::abs(turn[i]) / 2);
  }
  std::vector<Piece> pieces;
  for (size_t i = 0; i < segments; ++i) {
    const size_t j = (i + 1) % n;
    const Eigen::Vector2d d = dir(i);
    Piece line;
    line.start = w[i] + cut[i] * d;
    line.heading = std::atan2(d.y(), d.x());
    line.length = (w[j] - w[i]).norm() - cut[i] - cut[j];
    VISMAP_CHECK(line.length > 0, "corner radius too large for segment " << i);
    pieces.push_back(line);
    if (cut[j] > 0) {
      Piece arc;
      arc.start = w[j] - cut[j] * d;
      arc.heading = line.heading;
      arc.curvature = (turn[j] > 0 ? 1.0 : -1.0) / o.corner_radius;
      arc.length = std::abs(turn[j]) * o.corner_radius;
      pieces.push_back(arc);
    }
  }
  if (o.closed) {
    const std::vector<Piece> one = pieces;
    for (int lap = 1; lap < o.laps; ++lap) pieces.insert(pieces.end(), one.begin(), one.end());
    double left = o.overlap_m;
    for (const Piece& p : one) {
      if (left <= 0) break;
      Piece q = p;
      q.length = std::min(p.length, left);
      left -= q.length;
      pieces.push_back(q);
    }
  }
  return pieces;
}

}  // namespace

Json MotionOptions::ToJson() const {
  Json w = Json::array();
  for (const auto& p : waypoints) w.push_back({p.x(), p.y()});
  return Json{{"waypoints", w},
              {"closed", closed},
              {"laps", laps},
              {"overlap_m", overlap_m},
              {"corner_radius_m", corner_radius},
              {"speed_mps", speed},
              {"speed_variation", speed_variation},
              {"max_yaw_rate_deg_s", max_yaw_rate_deg_s},
              {"jerk_amplitude_m", jerk_amplitude},
              {"jerks_per_100m", jerks_per_100m},
              {"bump_every_m", bump_every_m},
              {"bump_pitch_deg", bump_pitch_deg},
              {"bump_height_m", bump_height_m},
              {"vibration_deg", vibration_deg}};
}

Trajectory::Trajectory(const MotionOptions& o, uint64_t seed)
    : bump_pitch_(o.bump_pitch_deg * kPi / 180),
      bump_height_(o.bump_height_m),
      vibration_(o.vibration_deg * kPi / 180),
      seed_(seed) {
  const std::vector<Piece> pieces = BuildPieces(o);
  std::vector<double> piece_end;
  for (const Piece& p : pieces) piece_end.push_back((piece_end.empty() ? 0.0 : piece_end.back()) + p.length);
  length_ = piece_end.back();
  Rng rng(seed);
  const double phase = rng.Uniform(0, 2 * kPi);
  // Jerks: short lateral oscillations at random places.
  struct Jerk {
    double s0, length, frequency, amplitude;
  };
  std::vector<Jerk> jerks;
  const int jerk_count = static_cast<int>(std::lround(o.jerks_per_100m * length_ / 100.0));
  for (int i = 0; i < jerk_count; ++i)
    jerks.push_back({rng.Uniform(2.0, length_ - 3.0), rng.Uniform(0.6, 1.2), rng.Uniform(1.0, 2.0),
                     o.jerk_amplitude * rng.Uniform(0.6, 1.0)});
  const double accel = 0.5;
  // Curve speed limits: v <= omega_max / |curvature| on an arc, reached by braking before it
  // and left by accelerating after it (v^2 = v_arc^2 + 2 a d).
  struct Limit {
    double s0, s1, v;
  };
  std::vector<Limit> limits;
  if (o.max_yaw_rate_deg_s > 0) {
    for (size_t i = 0; i < pieces.size(); ++i) {
      if (pieces[i].curvature == 0) continue;
      limits.push_back({piece_end[i] - pieces[i].length, piece_end[i],
                        o.max_yaw_rate_deg_s * kPi / 180 / std::abs(pieces[i].curvature)});
    }
  }
  auto curve_limit = [&](double s) {
    double v = std::numeric_limits<double>::infinity();
    for (const Limit& l : limits) {
      const double d = s < l.s0 ? l.s0 - s : (s > l.s1 ? s - l.s1 : 0.0);
      if (d < 2.0) v = std::min(v, std::sqrt(l.v * l.v + 2 * accel * d));
    }
    return v;
  };
  // Integrate the arc length s(t) at 1 kHz: ramp up, vary, slow in curves, brake to stop at the end.
  std::vector<double> s_of_t = {0.0};
  double s = 0.0, t = 0.0;
  while (s < length_ - 1e-6 && s_of_t.size() < 100000000) {
    double v = o.speed * (1.0 + o.speed_variation * std::sin(2 * kPi * t / 9.0 + phase));
    v = std::min(v, accel * t + 0.02);
    v = std::min(v, curve_limit(s));
    v = std::min(v, std::sqrt(2 * accel * std::max(0.0, length_ - s)) + 0.02);
    s = std::min(length_, s + v * kDt);
    t += kDt;
    s_of_t.push_back(s);
  }
  duration_ = t;
  // Positions (centre line plus lateral jerk), then heading from the velocity.
  size_t piece = 0;
  std::vector<double> heading_path(s_of_t.size());
  x_.resize(s_of_t.size());
  y_.resize(s_of_t.size());
  for (size_t i = 0; i < s_of_t.size(); ++i) {
    const double si = s_of_t[i];
    while (piece + 1 < pieces.size() && si > piece_end[piece]) ++piece;
    const double local = si - (piece_end[piece] - pieces[piece].length);
    double heading;
    Eigen::Vector2d p = Along(pieces[piece], local, &heading);
    double lateral = 0.0;
    for (const Jerk& j : jerks) {
      if (si > j.s0 && si < j.s0 + j.length) {
        const double a = (si - j.s0) / j.length;
        const double window = 0.5 - 0.5 * std::cos(2 * kPi * a);
        lateral += j.amplitude * window * std::sin(2 * kPi * j.frequency * i * kDt);
      }
    }
    p += lateral * Eigen::Vector2d(-std::sin(heading), std::cos(heading));
    x_[i] = p.x();
    y_[i] = p.y();
    heading_path[i] = heading;
  }
  theta_.resize(x_.size());
  double previous = heading_path[0];
  for (size_t i = 0; i < x_.size(); ++i) {
    const size_t a = i == 0 ? 0 : i - 1, b = std::min(x_.size() - 1, i + 1);
    const double dx = x_[b] - x_[a], dy = y_[b] - y_[a];
    double h = std::hypot(dx, dy) > 1e-6 ? std::atan2(dy, dx) : heading_path[i];
    h = previous + WrapAngle(h - previous);  // unwrapped
    theta_[i] = h;
    previous = h;
  }
  for (double sb = rng.Uniform(3.0, o.bump_every_m); sb < length_;
       sb += o.bump_every_m * rng.Uniform(0.5, 1.5)) {
    const auto it = std::lower_bound(s_of_t.begin(), s_of_t.end(), sb);
    bump_times_.push_back((it - s_of_t.begin()) * kDt);
  }
}

PlanarPose Trajectory::Planar(double t) const {
  const double f = std::clamp(t / kDt, 0.0, static_cast<double>(x_.size() - 1));
  const size_t i = std::min(static_cast<size_t>(f), x_.size() - 2);
  const double a = f - i;
  return {x_[i] + a * (x_[i + 1] - x_[i]), y_[i] + a * (y_[i + 1] - y_[i]),
          theta_[i] + a * (theta_[i + 1] - theta_[i])};
}

double Trajectory::YawRate(double t) const {
  return (Planar(t + 0.005).theta - Planar(t - 0.005).theta) / 0.01;
}

Rigid3d Trajectory::WorldFromRobot(double t) const {
  const PlanarPose p = Planar(t);
  double pitch = vibration_ * (std::sin(2 * kPi * 3.1 * t + (seed_ % 7)) + 0.5 * std::sin(2 * kPi * 7.3 * t));
  double roll =
      vibration_ * (std::sin(2 * kPi * 2.3 * t + (seed_ % 5)) + 0.5 * std::sin(2 * kPi * 5.9 * t + 1));
  double z = 0.0;
  for (double tb : bump_times_) {
    const double d = t - tb;
    if (d < 0 || d > 1.5) continue;
    const double envelope = std::exp(-d / 0.25) * std::sin(2 * kPi * 4.0 * d);
    pitch += bump_pitch_ * envelope;
    roll += 0.3 * bump_pitch_ * envelope;
    z += bump_height_ * std::exp(-d / 0.25) * std::sin(2 * kPi * 2.0 * d);
  }
  const Eigen::Matrix3d rotation =
      (Eigen::AngleAxisd(p.theta, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return Rigid3d(rotation, Eigen::Vector3d(p.x, p.y, z));
}

std::vector<Eigen::Vector2d> Trajectory::Polyline(double step_s) const {
  std::vector<Eigen::Vector2d> points;
  for (double t = 0; t <= duration_; t += step_s) {
    const PlanarPose p = Planar(t);
    points.emplace_back(p.x, p.y);
  }
  return points;
}

Json OdometryErrorModel::ToJson() const {
  return Json{{"rate_hz", rate_hz},
              {"wheel_base_m", wheel_base_m},
              {"scale_right", scale_right},
              {"scale_left", scale_left},
              {"scale_walk_per_sqrt_m", scale_walk_per_sqrt_m},
              {"noise_per_sqrt_m", noise_per_sqrt_m},
              {"tick_m", tick_m},
              {"model",
               "per step: true increment -> wheel distances d_r, d_l; d *= 1 + scale (+ random walk); "
               "d += noise * sqrt(|d|) * N(0,1); integrated as a differential drive"}};
}

OdometryErrorModel OdometryErrorModel::Scaled(double f) const {
  OdometryErrorModel m = *this;
  m.scale_right *= f;
  m.scale_left *= f;
  m.scale_walk_per_sqrt_m *= f;
  m.noise_per_sqrt_m *= f;
  return m;
}

std::vector<OdometryRow> SimulateOdometry(const Trajectory& trajectory, const OdometryErrorModel& m,
                                          double t0, uint64_t seed) {
  Rng rng(seed);
  std::vector<OdometryRow> rows;
  const PlanarPose start = trajectory.Planar(0.0);
  PlanarPose previous = start;
  OdometryRow row;
  double walk_right = 0, walk_left = 0, distance_right = 0, distance_left = 0;
  const int64_t steps = static_cast<int64_t>(std::floor(trajectory.duration() * m.rate_hz));
  for (int64_t k = 0; k <= steps; ++k) {
    const double t = k / m.rate_hz;
    const PlanarPose p = trajectory.Planar(t);
    if (k > 0) {
      // True increment in the previous robot frame, as a differential-drive arc.
      const double c = std::cos(previous.theta), s = std::sin(previous.theta);
      const double dx = c * (p.x - previous.x) + s * (p.y - previous.y);
      const double dy = -s * (p.x - previous.x) + c * (p.y - previous.y);
      const double dtheta = p.theta - previous.theta;
      const double chord = std::hypot(dx, dy);
      const double half = dtheta / 2;
      const double arc = std::abs(half) > 1e-9 ? chord * half / std::sin(half) : chord;
      const double ds = dx >= 0 ? arc : -arc;
      double d_right = ds + dtheta * m.wheel_base_m / 2, d_left = ds - dtheta * m.wheel_base_m / 2;
      walk_right += m.scale_walk_per_sqrt_m * std::sqrt(std::abs(d_right)) * rng.Gaussian();
      walk_left += m.scale_walk_per_sqrt_m * std::sqrt(std::abs(d_left)) * rng.Gaussian();
      d_right *= 1.0 + m.scale_right + walk_right;
      d_left *= 1.0 + m.scale_left + walk_left;
      d_right += m.noise_per_sqrt_m * std::sqrt(std::abs(d_right)) * rng.Gaussian();
      d_left += m.noise_per_sqrt_m * std::sqrt(std::abs(d_left)) * rng.Gaussian();
      distance_right += d_right;
      distance_left += d_left;
      const double ds_measured = (d_right + d_left) / 2,
                   dtheta_measured = (d_right - d_left) / m.wheel_base_m;
      const double mid = row.theta + dtheta_measured / 2;
      const double half_m = dtheta_measured / 2;
      const double chord_m = std::abs(half_m) > 1e-9 ? ds_measured * std::sin(half_m) / half_m : ds_measured;
      row.x += chord_m * std::cos(mid);
      row.y += chord_m * std::sin(mid);
      row.theta = WrapAngle(row.theta + dtheta_measured);
    }
    row.t = t0 + t;
    row.counter = k;
    row.ticks_right = static_cast<int64_t>(std::llround(distance_right / m.tick_m));
    row.ticks_left = static_cast<int64_t>(std::llround(distance_left / m.tick_m));
    rows.push_back(row);
    previous = p;
  }
  (void)start;
  return rows;
}

}  // namespace vismap::synth
