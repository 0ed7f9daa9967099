#include "core/trajectory/pose_track.hpp"

#include <algorithm>
#include <cmath>

#include "core/base/error.hpp"
#include "core/base/input_limits.hpp"

namespace navcal::core {

namespace {

bool IsIdentity(const Eigen::Quaterniond& q) {
  return q.x() == 0.0 && q.y() == 0.0 && q.z() == 0.0 && std::abs(q.w()) == 1.0;
}

bool SamePose(const TimedPose3& a, const TimedPose3& b) {
  return a.position_m == b.position_m && a.orientation.coeffs() == b.orientation.coeffs();
}

}  // namespace

bool PoseTrack::IsPlanarXY() const {
  constexpr double kFlatM = 1e-9, kFlatQ = 1e-9;  // rounding of 9-decimal text files
  for (const auto& p : poses) {
    if (std::abs(p.position_m.z() - poses.front().position_m.z()) > kFlatM) return false;
    if (std::abs(p.orientation.x()) > kFlatQ || std::abs(p.orientation.y()) > kFlatQ) return false;
  }
  return true;
}

std::string SampleOrigin::Describe(std::size_t number) const {
  return unit.empty() ? source + ":" + std::to_string(number) : source + ": " + unit + " " + std::to_string(number);
}

PoseTrack MakePoseTrack(std::vector<TimedPose3> samples, const std::vector<std::size_t>& numbers, bool has_orientation,
                        const SampleOrigin& origin, const std::string& format) {
  PoseTrack track;
  track.source = origin.source;
  track.format = format;
  std::size_t first_duplicate = 0, conflicting = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    auto& s = samples[i];
    if (!std::isfinite(s.t_s) || !s.position_m.allFinite() || !s.orientation.coeffs().allFinite())
      throw InputError(origin.Describe(numbers[i]) + ": not a finite number");
    // Ranges of physical sense (core/base/input_limits.hpp): a finite 1e19 m coordinate is no
    // position, and would turn path lengths and drift rates into nonsense beside plausible ones.
    if (std::abs(s.t_s) > InputLimits::kTimeS)
      throw InputError(origin.Describe(numbers[i]) + ": time " + std::to_string(s.t_s) + " s is out of range (|t| <= " +
                       std::to_string(static_cast<long long>(InputLimits::kTimeS)) + " s)");
    if (s.position_m.cwiseAbs().maxCoeff() > InputLimits::kFloorMm / 1000.0)
      throw InputError(origin.Describe(numbers[i]) + ": a coordinate beyond " +
                       std::to_string(static_cast<long long>(InputLimits::kFloorMm / 1000.0)) + " m is out of range");
    const double norm = s.orientation.coeffs().stableNorm();  // norm() overflows for components near 1e200
    if (norm < 1e-6) throw InputError(origin.Describe(numbers[i]) + ": zero quaternion");
    s.orientation.coeffs() /= norm;
    if (!track.poses.empty()) {
      const auto& last = track.poses.back();
      if (s.t_s == last.t_s) {
        if (track.duplicates_dropped++ == 0) first_duplicate = numbers[i];
        if (!SamePose(s, last)) ++conflicting;
        continue;
      }
      if (s.t_s < last.t_s)
        throw InputError(origin.Describe(numbers[i]) + ": time " + std::to_string(s.t_s) +
                         " s is before the previous sample's " + std::to_string(last.t_s) + " s");
    }
    track.poses.push_back(s);
  }
  if (track.poses.size() < 2) throw InputError(origin.source + ": a trajectory needs at least 2 samples");
  track.has_orientation = has_orientation;
  if (track.duplicates_dropped > 0) {
    const std::string dup = std::to_string(track.duplicates_dropped) +
                            " sample(s) repeating the previous time stamp dropped (first at " +
                            origin.Describe(first_duplicate) + "; " + std::to_string(conflicting) +
                            " with a different pose, the first sample of each stamp kept)";
    track.note += (track.note.empty() ? "" : "; ") + dup;
  }
  return track;
}

std::optional<TimedPose3> InterpolatePose(const PoseTrack& track, double t_s, double max_gap_s) {
  const auto& p = track.poses;
  if (p.empty() || !(t_s >= p.front().t_s) || !(t_s <= p.back().t_s)) return std::nullopt;
  const auto it = std::upper_bound(p.begin(), p.end(), t_s, [](double t, const TimedPose3& q) { return t < q.t_s; });
  if (it == p.end()) return p.back();
  const auto& b = *it;
  const auto& a = *(it - 1);
  if (t_s == a.t_s) return a;
  if (b.t_s - a.t_s > max_gap_s) return std::nullopt;
  const double u = (t_s - a.t_s) / (b.t_s - a.t_s);
  return TimedPose3{t_s, a.position_m + u * (b.position_m - a.position_m), a.orientation.slerp(u, b.orientation)};
}

void DropPlaceholderOrientations(PoseTrack& track) {
  if (!track.has_orientation) return;
  for (const auto& p : track.poses)
    if (!IsIdentity(p.orientation)) return;
  track.has_orientation = false;
  track.note = "every orientation is the identity: read as no heading" + (track.note.empty() ? "" : "; " + track.note);
}

TimedPose3 PlanarPose(double t_s, double x_m, double y_m, double yaw_rad) {
  return {t_s, {x_m, y_m, 0.0}, Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()))};
}

double YawOf(const Eigen::Quaterniond& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

}  // namespace navcal::core
