// navcal map --calib CALIB.yaml --points PIXELS.csv --out FLOOR.csv
#include <cmath>
#include <sstream>

#include "core/base/atomic_file.hpp"
#include "core/base/csv.hpp"
#include "tools/commands/command.hpp"
#include "tools/io/calibration_file.hpp"

namespace navcal::tools {
namespace {

struct MapOptions {
  std::string calib, points, out;
};

// Output columns: the input's, then x_mm, y_mm, extrapolated, se_x_mm, se_y_mm. Columns of the
// input with these names are overwritten in place rather than repeated.
int RunMap(const MapOptions& o) {
  const CalibrationFile calibration = ReadCalibrationFile(o.calib);
  const core::CsvTable table = core::CsvTable::Read(o.points);
  const std::size_t px = table.RequireColumn("px"), py = table.RequireColumn("py");
  std::vector<std::string> header = table.header();
  auto column = [&header](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return i;
    }
    header.push_back(name);
    return header.size() - 1;
  };
  const std::size_t cx = column("x_mm"), cy = column("y_mm"), ce = column("extrapolated");
  const std::size_t csx = column("se_x_mm"), csy = column("se_y_mm");
  std::ostringstream out;
  for (std::size_t i = 0; i < header.size(); ++i) out << (i ? "," : "") << core::CsvEscape(header[i]);
  out << "\n";
  out.precision(10);
  for (std::size_t row = 0; row < table.rows(); ++row) {
    const Eigen::Vector2d pixel(table.Number(row, px), table.Number(row, py));
    const Eigen::Vector2d floor = calibration.model.Map(pixel) * 1000.0;
    const Eigen::Vector2d se = calibration.model.StandardError(pixel) * 1000.0;
    std::vector<std::string> fields = table.Row(row);
    fields.resize(header.size());
    // A figure the calibration cannot give (no covariance in the file: no standard error) is an
    // empty field, never nan.
    auto put = [&fields](std::size_t i, double v) {
      std::ostringstream s;
      s.precision(10);
      if (std::isfinite(v)) s << v;
      fields[i] = s.str();
    };
    put(cx, floor.x());
    put(cy, floor.y());
    fields[ce] = calibration.Inside(pixel) ? "0" : "1";
    put(csx, se.x());
    put(csy, se.y());
    for (std::size_t i = 0; i < fields.size(); ++i) out << (i ? "," : "") << core::CsvEscape(fields[i]);
    out << "\n";
  }
  core::WriteFileAtomic(o.out, out.str());
  return 0;
}

}  // namespace

void AddMapCommand(CLI::App& app, CommandRun* run) {
  auto options = std::make_shared<MapOptions>();
  CLI::App* cmd = app.add_subcommand("map", Describe("map"));
  cmd->add_option("--calib", options->calib, "calibration file (from navcal calibrate)")->required();
  cmd->add_option("--points", options->points, "CSV with px,py columns (others are passed through)")->required();
  cmd->add_option("--out", options->out, "CSV to write: the input columns plus x_mm,y_mm,extrapolated")->required();
  cmd->callback([options, run] { *run = [options] { return RunMap(*options); }; });
}

}  // namespace navcal::tools
