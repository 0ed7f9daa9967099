#include "core/evaluation/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/base/csv.hpp"
#include "core/base/error.hpp"
#include "core/base/input_limits.hpp"

namespace navcal::core {

Trajectory::Trajectory(std::vector<TimedPose> poses, bool has_heading)
    : poses_(std::move(poses)), has_heading_(has_heading) {
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    const auto& p = poses_[i];
    if (!std::isfinite(p.t_s) || !std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.theta_rad))
      throw std::invalid_argument("trajectory sample " + std::to_string(i) + " is not finite");
    if (i > 0 && !(p.t_s > poses_[i - 1].t_s))
      throw std::invalid_argument("trajectory times not strictly increasing at sample " + std::to_string(i));
  }
}

std::optional<std::size_t> Trajectory::Bracket(double t_s, double max_gap_s) const {
  if (poses_.empty() || !(t_s >= poses_.front().t_s) || !(t_s <= poses_.back().t_s)) return std::nullopt;
  if (poses_.size() == 1) return 0;
  auto it = std::upper_bound(poses_.begin(), poses_.end(), t_s, [](double t, const TimedPose& p) { return t < p.t_s; });
  std::size_t i = static_cast<std::size_t>(it - poses_.begin());
  i = i == 0 ? 0 : i - 1;
  if (i + 1 >= poses_.size()) i = poses_.size() - 2;
  if (poses_[i + 1].t_s - poses_[i].t_s > max_gap_s && t_s != poses_[i].t_s && t_s != poses_[i + 1].t_s)
    return std::nullopt;
  return i;
}

std::optional<Eigen::Vector2d> Trajectory::PositionAt(double t_s, double max_gap_s) const {
  const auto i = Bracket(t_s, max_gap_s);
  if (!i) return std::nullopt;
  if (poses_.size() == 1) return poses_[0].position();
  const auto& a = poses_[*i];
  const auto& b = poses_[*i + 1];
  const double u = (t_s - a.t_s) / (b.t_s - a.t_s);
  return a.position() + u * (b.position() - a.position());
}

std::optional<double> Trajectory::HeadingAt(double t_s, double max_gap_s) const {
  if (!has_heading_) return std::nullopt;
  const auto i = Bracket(t_s, max_gap_s);
  if (!i) return std::nullopt;
  if (poses_.size() == 1) return poses_[0].theta_rad;
  const auto& a = poses_[*i];
  const auto& b = poses_[*i + 1];
  const double u = (t_s - a.t_s) / (b.t_s - a.t_s);
  return WrapAngle(a.theta_rad + u * WrapAngle(b.theta_rad - a.theta_rad));
}

std::optional<Pose2> Trajectory::PoseAt(double t_s, double max_gap_s) const {
  const auto p = PositionAt(t_s, max_gap_s);
  if (!p) return std::nullopt;
  return Pose2{p->x(), p->y(), has_heading_ ? *HeadingAt(t_s, max_gap_s) : 0.0};
}

std::vector<double> Trajectory::PathLengths() const {
  std::vector<double> s(poses_.size(), 0.0);
  for (std::size_t i = 1; i < poses_.size(); ++i)
    s[i] = s[i - 1] + (poses_[i].position() - poses_[i - 1].position()).norm();
  return s;
}

Trajectory Trajectory::Shifted(double dt_s) const {
  auto p = poses_;
  for (auto& q : p) q.t_s += dt_s;
  return Trajectory(std::move(p), has_heading_);
}

Trajectory Trajectory::Transformed(const Pose2& a_from_this) const {
  auto p = poses_;
  for (auto& q : p) {
    const Pose2 m = a_from_this * q.pose();
    q.x_m = m.x_m;
    q.y_m = m.y_m;
    if (has_heading_) q.theta_rad = m.theta_rad;
  }
  return Trajectory(std::move(p), has_heading_);
}

std::vector<double> Trajectory::UnwrappedHeadings() const {
  std::vector<double> h(poses_.size(), 0.0);
  for (std::size_t i = 0; i < poses_.size(); ++i)
    h[i] = i == 0 ? poses_[0].theta_rad : h[i - 1] + WrapAngle(poses_[i].theta_rad - poses_[i - 1].theta_rad);
  return h;
}

Trajectory Trajectory::Smoothed(double window_s) const {
  if (window_s <= 0.0 || poses_.size() < 3) return *this;
  const auto h = UnwrappedHeadings();
  // Prefix sums make each window mean O(1); the window is found by binary search.
  const std::size_t n = poses_.size();
  std::vector<double> px(n + 1, 0.0), py(n + 1, 0.0), ph(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    px[i + 1] = px[i] + poses_[i].x_m;
    py[i + 1] = py[i] + poses_[i].y_m;
    ph[i + 1] = ph[i] + h[i];
  }
  const auto by_time = [](const TimedPose& p, double t) { return p.t_s < t; };
  std::vector<TimedPose> out = poses_;
  for (std::size_t i = 0; i < n; ++i) {
    // A centred window must stay symmetric near the ends, or the ends shift in time.
    const double t = poses_[i].t_s;
    const double reach = std::min({window_s / 2.0, t - poses_.front().t_s, poses_.back().t_s - t});
    const auto lo = static_cast<std::size_t>(std::lower_bound(poses_.begin(), poses_.end(), t - reach - 1e-9, by_time) -
                                             poses_.begin());
    const auto hi = static_cast<std::size_t>(std::lower_bound(poses_.begin(), poses_.end(), t + reach + 1e-9, by_time) -
                                             poses_.begin());
    const std::size_t top = std::max(hi, i + 1);
    const double count = static_cast<double>(top - lo);
    out[i].x_m = (px[top] - px[lo]) / count;
    out[i].y_m = (py[top] - py[lo]) / count;
    if (has_heading_) out[i].theta_rad = WrapAngle((ph[top] - ph[lo]) / count);
  }
  return Trajectory(std::move(out), has_heading_);
}

Trajectory Trajectory::WithMotionHeading(double half_window_s, double min_speed_m_s) const {
  std::vector<TimedPose> out = poses_;
  double held = 0.0;
  bool have = false;
  std::vector<bool> valid(poses_.size(), false);
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    const double t = poses_[i].t_s;
    const double ta = std::max(StartTime(), t - half_window_s), tb = std::min(EndTime(), t + half_window_s);
    if (tb - ta <= 0.0) continue;
    const Eigen::Vector2d d = *PositionAt(tb) - *PositionAt(ta);
    if (d.norm() / (tb - ta) >= min_speed_m_s) {
      held = std::atan2(d.y(), d.x());
      have = true;
      valid[i] = true;
    }
    out[i].theta_rad = held;
  }
  // Samples before the first motion take the first valid heading.
  if (have) {
    std::size_t first = 0;
    while (!valid[first]) ++first;
    for (std::size_t i = 0; i < first; ++i) out[i].theta_rad = out[first].theta_rad;
  }
  return Trajectory(std::move(out), true);
}

namespace {

constexpr std::array<const char*, 8> kTumFields = {"t", "x", "y", "z", "qx", "qy", "qz", "qw"};

std::string ReadWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// Checks order and builds the trajectory, naming the offending line.
Trajectory Build(std::vector<TimedPose> poses, const std::vector<std::size_t>& lines, bool heading,
                 const std::string& source) {
  if (poses.size() < 2) throw InputError(source + ": a trajectory needs at least 2 samples");
  for (std::size_t i = 1; i < poses.size(); ++i)
    if (!(poses[i].t_s > poses[i - 1].t_s))
      throw InputError(source + ":" + std::to_string(lines[i]) + ": time is not after the previous sample's");
  return Trajectory(std::move(poses), heading);
}

}  // namespace

Trajectory ParseTumTrajectory(const std::string& text, const std::string& source) {
  std::vector<TimedPose> poses;
  std::vector<std::size_t> lines;
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    std::vector<double> v;
    std::vector<std::string> tokens;
    std::string token;
    while (fields >> token) {
      tokens.push_back(token);
      const auto d = ParseFiniteDouble(token);
      if (!d) throw InputError(source + ":" + std::to_string(number) + ": '" + token + "' is not a finite number");
      v.push_back(*d);
    }
    if (v.size() != 8)
      throw InputError(source + ":" + std::to_string(number) + ": expected 8 fields (t x y z qx qy qz qw), found " +
                       std::to_string(v.size()));
    // Ranges of physical sense (InputLimits); a quaternion's components beyond 1e6 would
    // overflow its squares.
    constexpr double kM = InputLimits::kFloorMm / 1000.0;
    const std::array<double, 8> limit = {InputLimits::kTimeS, kM, kM, kM, 1e6, 1e6, 1e6, 1e6};
    for (std::size_t k = 0; k < 8; ++k) {
      if (std::abs(v[k]) > limit[k])
        throw InputError(source + ":" + std::to_string(number) + ": field " + std::to_string(k + 1) + " (" +
                         kTumFields[k] + "): " + tokens[k] +
                         " is out of range (|value| <= " + std::to_string(static_cast<long long>(limit[k])) + ")");
    }
    const double qx = v[4], qy = v[5], qz = v[6], qw = v[7];
    if (qx * qx + qy * qy + qz * qz + qw * qw < 1e-12)
      throw InputError(source + ":" + std::to_string(number) + ": zero quaternion");
    const double yaw = std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
    poses.push_back({v[0], v[1], v[2], yaw});
    lines.push_back(number);
  }
  return Build(std::move(poses), lines, true, source);
}

Trajectory ReadTumTrajectory(const std::string& path) { return ParseTumTrajectory(ReadWhole(path), path); }

Trajectory ReadCsvTrajectory(const std::string& path) {
  const CsvTable table = CsvTable::Read(path);
  const std::size_t ct = table.RequireColumn("t_s"), cx = table.RequireColumn("x_mm"), cy = table.RequireColumn("y_mm");
  const auto ch = table.FindColumn("theta_rad");
  std::vector<TimedPose> poses;
  std::vector<std::size_t> lines;
  for (std::size_t r = 0; r < table.rows(); ++r) {
    constexpr double kT = InputLimits::kTimeS, kMm = InputLimits::kFloorMm;
    poses.push_back({table.Number(r, ct, -kT, kT), table.Number(r, cx, -kMm, kMm) * 1e-3,
                     table.Number(r, cy, -kMm, kMm) * 1e-3, ch ? table.Number(r, *ch, -kT, kT) : 0.0});
    lines.push_back(table.LineOf(r));
  }
  return Build(std::move(poses), lines, ch.has_value(), path);
}

Trajectory ReadTrajectory(const std::string& path) {
  if (EndsWith(path, ".csv")) return ReadCsvTrajectory(path);
  if (EndsWith(path, ".tum") || EndsWith(path, ".txt")) return ReadTumTrajectory(path);
  const std::string text = ReadWhole(path);
  // Sniff: a CSV has a header with commas, a TUM file has numbers separated by spaces.
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (line.find(',') != std::string::npos) return ReadCsvTrajectory(path);
    break;
  }
  return ParseTumTrajectory(text, path);
}

std::string FormatTumTrajectory(const Trajectory& trajectory) {
  std::string out = "# t x y z qx qy qz qw (metres, yaw-only quaternion)\n";
  char buf[256];
  for (const auto& p : trajectory.poses()) {
    const double half = trajectory.has_heading() ? p.theta_rad / 2.0 : 0.0;
    std::snprintf(buf, sizeof buf, "%.9f %.9f %.9f 0 0 0 %.9f %.9f\n", p.t_s, p.x_m, p.y_m, std::sin(half),
                  std::cos(half));
    out += buf;
  }
  return out;
}

std::string FormatCsvTrajectory(const Trajectory& trajectory) {
  std::string out = trajectory.has_heading() ? "t_s,x_mm,y_mm,theta_rad\n" : "t_s,x_mm,y_mm\n";
  char buf[256];
  for (const auto& p : trajectory.poses()) {
    if (trajectory.has_heading())
      std::snprintf(buf, sizeof buf, "%.6f,%.4f,%.4f,%.7f\n", p.t_s, p.x_m * 1e3, p.y_m * 1e3, p.theta_rad);
    else
      std::snprintf(buf, sizeof buf, "%.6f,%.4f,%.4f\n", p.t_s, p.x_m * 1e3, p.y_m * 1e3);
    out += buf;
  }
  return out;
}

}  // namespace navcal::core
