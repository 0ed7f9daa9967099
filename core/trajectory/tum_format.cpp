#include "core/trajectory/tum_format.hpp"

#include <cstdio>

#include "core/trajectory/text_lines.hpp"

namespace navcal::core {

PoseTrack ParseTum(const std::string& text, const std::string& source) {
  std::vector<TimedPose3> poses;
  std::vector<std::size_t> lines;
  bool no_heading = false;
  ForEachDataLine(
      text, source, [&](const std::string& comment) { no_heading = no_heading || comment == kTumNoHeadingComment; },
      [&](std::size_t line, const std::vector<double>& v) {
        if (v.size() != 8)
          throw InputError(source + ":" + std::to_string(line) + ": expected 8 fields (t x y z qx qy qz qw), found " +
                           std::to_string(v.size()));
        poses.push_back({v[0], {v[1], v[2], v[3]}, Eigen::Quaterniond(v[7], v[4], v[5], v[6])});
        lines.push_back(line);
      });
  PoseTrack track = MakePoseTrack(std::move(poses), lines, !no_heading, {source, ""}, "tum");
  DropPlaceholderOrientations(track);
  if (no_heading) track.note = "marked as having no heading" + (track.note.empty() ? "" : "; " + track.note);
  return track;
}

std::string FormatTum(const PoseTrack& track) {
  std::string out = "# t x y z qx qy qz qw (seconds, metres)\n";
  if (!track.has_orientation) out += std::string(kTumNoHeadingComment) + "\n";
  char buf[320];
  for (const auto& p : track.poses) {
    const auto& q = track.has_orientation ? p.orientation : Eigen::Quaterniond::Identity();
    std::snprintf(buf, sizeof buf, "%.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", p.t_s, p.position_m.x(),
                  p.position_m.y(), p.position_m.z(), q.x(), q.y(), q.z(), q.w());
    out += buf;
  }
  return out;
}

}  // namespace navcal::core
