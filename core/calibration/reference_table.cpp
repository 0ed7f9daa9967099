#include "core/calibration/reference_table.hpp"

#include "core/base/csv.hpp"
#include "core/base/error.hpp"

namespace navcal::core {

std::vector<ReferencePoint> ReadReferenceTable(const std::string& path) {
  const CsvTable table = CsvTable::Read(path);
  const std::size_t px = table.RequireColumn("px"), py = table.RequireColumn("py");
  const std::size_t x = table.RequireColumn("x_mm"), y = table.RequireColumn("y_mm");
  const auto id = table.FindColumn("id");
  if (table.rows() == 0) throw InputError(path + ": the table has a header but no points");
  std::vector<ReferencePoint> points;
  for (std::size_t row = 0; row < table.rows(); ++row) {
    ReferencePoint p;
    p.id = id ? table.Field(row, *id) : std::to_string(row + 1);
    if (p.id.empty()) throw InputError(path + ":" + std::to_string(table.LineOf(row)) + ": empty id");
    p.pixel_in_image = {table.Number(row, px), table.Number(row, py)};
    p.point_in_floor_m = {table.Number(row, x) / 1000.0, table.Number(row, y) / 1000.0};
    points.push_back(p);
  }
  return points;
}

}  // namespace navcal::core
