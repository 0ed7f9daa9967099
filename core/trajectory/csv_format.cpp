#include "core/trajectory/csv_format.hpp"

#include <cstdio>

#include "core/base/csv.hpp"
#include "core/base/error.hpp"

namespace navcal::core {

PoseTrack ParseCsvTrajectory(const std::string& text, const std::string& source) {
  const CsvTable table = CsvTable::Parse(text, source);
  const std::size_t ct = table.RequireColumn("t_s"), cx = table.RequireColumn("x_mm"), cy = table.RequireColumn("y_mm");
  const auto cz = table.FindColumn("z_mm");
  const auto ch = table.FindColumn("theta_rad");
  const bool heading = ch && table.rows() > 0 && !table.Field(0, *ch).empty();
  std::vector<TimedPose3> poses;
  std::vector<std::size_t> lines;
  for (std::size_t r = 0; r < table.rows(); ++r) {
    if (ch && table.Field(r, *ch).empty() == heading)
      throw InputError(source + ":" + std::to_string(table.LineOf(r)) + ": column 'theta_rad' is " +
                       (heading ? "empty here but not on the first row" : "filled here but empty on the first row"));
    TimedPose3 p = PlanarPose(table.Number(r, ct), table.Number(r, cx) * 1e-3, table.Number(r, cy) * 1e-3,
                              heading ? table.Number(r, *ch) : 0.0);
    if (cz) p.position_m.z() = table.Number(r, *cz) * 1e-3;
    poses.push_back(p);
    lines.push_back(table.LineOf(r));
  }
  PoseTrack track = MakePoseTrack(std::move(poses), lines, heading, {source, ""}, "csv");
  if (!heading) track.note = "no theta_rad: no heading" + (track.note.empty() ? "" : "; " + track.note);
  return track;
}

std::string FormatCsvTrajectory(const PoseTrack& track) {
  bool flat = true;
  for (const auto& p : track.poses) flat = flat && p.position_m.z() == 0.0;
  std::string out = flat ? "t_s,x_mm,y_mm,theta_rad\n" : "t_s,x_mm,y_mm,z_mm,theta_rad\n";
  char buf[256];
  for (const auto& p : track.poses) {
    int n = std::snprintf(buf, sizeof buf, "%.9f,%.6f,%.6f,", p.t_s, p.position_m.x() * 1e3, p.position_m.y() * 1e3);
    if (!flat) n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "%.6f,", p.position_m.z() * 1e3);
    if (track.has_orientation)
      std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "%.9f", YawOf(p.orientation));
    out += buf;
    out += "\n";
  }
  return out;
}

}  // namespace navcal::core
