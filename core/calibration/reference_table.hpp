#pragma once

#include <string>
#include <vector>

#include "core/calibration/floor_calibration.hpp"

namespace navcal::core {

/// Reads a reference table (CSV with header `px,py,x_mm,y_mm`, any column order, optional `id`;
/// otherwise the 1-based row number is the id). Throws InputError naming the file and line for a
/// missing file or column, a non-finite value, a value beyond InputLimits (|px|, |py| <= 1e5
/// pixels, |x_mm|, |y_mm| <= 1e6 mm), or a table without rows.
std::vector<ReferencePoint> ReadReferenceTable(const std::string& path);
/// The same for the text of a table; `source` names it in messages.
std::vector<ReferencePoint> ParseReferenceTable(const std::string& text, const std::string& source);

}  // namespace navcal::core
