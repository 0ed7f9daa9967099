#pragma once

#include <string>
#include <vector>

#include "core/calibration/floor_calibration.hpp"

namespace navcal::core {

/// Reads a reference table (CSV with header `px,py,x_mm,y_mm`, any column order, optional `id`;
/// otherwise the 1-based row number is the id). Throws InputError naming the file and line for a
/// missing file or column, a non-finite value, or a table without rows.
std::vector<ReferencePoint> ReadReferenceTable(const std::string& path);

}  // namespace navcal::core
