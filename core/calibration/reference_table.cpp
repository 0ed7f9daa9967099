#include "core/calibration/reference_table.hpp"

#include "core/base/csv.hpp"
#include "core/base/error.hpp"
#include "core/base/input_limits.hpp"

namespace navcal::core {
namespace {

std::vector<ReferencePoint> PointsOf(const CsvTable& table) {
  const std::string& source = table.source();
  const std::size_t px = table.RequireColumn("px"), py = table.RequireColumn("py");
  const std::size_t x = table.RequireColumn("x_mm"), y = table.RequireColumn("y_mm");
  const auto id = table.FindColumn("id");
  if (table.rows() == 0) throw InputError(source + ": the table has a header but no points");
  constexpr double kPx = InputLimits::kPixel, kMm = InputLimits::kFloorMm;
  std::vector<ReferencePoint> points;
  for (std::size_t row = 0; row < table.rows(); ++row) {
    ReferencePoint p;
    p.id = id ? table.Field(row, *id) : std::to_string(row + 1);
    if (p.id.empty()) throw InputError(source + ":" + std::to_string(table.LineOf(row)) + ": empty id");
    p.pixel_in_image = {table.Number(row, px, -kPx, kPx), table.Number(row, py, -kPx, kPx)};
    p.point_in_floor_m = {table.Number(row, x, -kMm, kMm) / 1000.0, table.Number(row, y, -kMm, kMm) / 1000.0};
    points.push_back(p);
  }
  return points;
}

}  // namespace

std::vector<ReferencePoint> ReadReferenceTable(const std::string& path) { return PointsOf(CsvTable::Read(path)); }

std::vector<ReferencePoint> ParseReferenceTable(const std::string& text, const std::string& source) {
  return PointsOf(CsvTable::Parse(text, source));
}

}  // namespace navcal::core
