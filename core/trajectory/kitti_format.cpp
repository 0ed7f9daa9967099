#include "core/trajectory/kitti_format.hpp"

#include <cstdio>

#include "core/trajectory/text_lines.hpp"

namespace navcal::core {

PoseTrack ParseKitti(const std::string& text, const std::string& source,
                     const std::optional<std::vector<double>>& times_s) {
  // A rotation read from 6-9 printed digits is orthonormal to about 1e-6; 1e-4 refuses only
  // matrices that are not rotations at all (a transposed or scaled file).
  constexpr double kOrthonormalTolerance = 1e-4;
  std::vector<TimedPose3> poses;
  std::vector<std::size_t> lines;
  ForEachDataLine(
      text, source, [](const std::string&) {},
      [&](std::size_t line, const std::vector<double>& v) {
        const std::string where = source + ":" + std::to_string(line);
        if (v.size() != 12)
          throw InputError(where + ": expected 12 fields (a 3 x 4 pose matrix row by row), found " +
                           std::to_string(v.size()));
        Eigen::Matrix3d r;
        r << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
        if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > kOrthonormalTolerance ||
            r.determinant() < 0.0)
          throw InputError(where + ": the 3 x 3 part is not a rotation matrix");
        const std::size_t k = poses.size();
        double t = static_cast<double>(k) * kKittiFramePeriodS;
        if (times_s) {
          if (k >= times_s->size())
            throw InputError(where + ": more poses than times (" + std::to_string(times_s->size()) + ")");
          t = (*times_s)[k];
        }
        poses.push_back({t, {v[3], v[7], v[11]}, Eigen::Quaterniond(r)});
        lines.push_back(line);
      });
  if (times_s && times_s->size() != poses.size())
    throw InputError(source + ": " + std::to_string(poses.size()) + " poses but " + std::to_string(times_s->size()) +
                     " times");
  PoseTrack track = MakePoseTrack(std::move(poses), lines, true, {source, ""}, "kitti");
  if (!times_s) track.note = "no times file: frame k at k x 0.1 s" + (track.note.empty() ? "" : "; " + track.note);
  return track;
}

std::vector<double> ParseKittiTimes(const std::string& text, const std::string& source) {
  std::vector<double> times;
  ForEachDataLine(
      text, source, [](const std::string&) {},
      [&](std::size_t line, const std::vector<double>& v) {
        if (v.size() != 1)
          throw InputError(source + ":" + std::to_string(line) + ": expected 1 field (a time in seconds), found " +
                           std::to_string(v.size()));
        times.push_back(v[0]);
      });
  if (times.empty()) throw InputError(source + ": no times");
  return times;
}

std::string FormatKitti(const PoseTrack& track) {
  std::string out;
  char buf[400];
  for (const auto& p : track.poses) {
    const Eigen::Matrix3d r = p.orientation.toRotationMatrix();
    const Eigen::Vector3d& t = p.position_m;
    std::snprintf(buf, sizeof buf, "%.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e\n", r(0, 0), r(0, 1),
                  r(0, 2), t.x(), r(1, 0), r(1, 1), r(1, 2), t.y(), r(2, 0), r(2, 1), r(2, 2), t.z());
    out += buf;
  }
  return out;
}

}  // namespace navcal::core
