#pragma once

#include <cmath>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

/// std::optional<T> in the reports' JSON: nullopt is null, and null reads back as nullopt (a
/// figure the data cannot support is null in report.json, never NaN).
template <typename T>
struct nlohmann::adl_serializer<std::optional<T>> {
  static void to_json(nlohmann::json& j, const std::optional<T>& value) {
    if (value) {
      j = *value;
    } else {
      j = nullptr;
    }
  }
  static void from_json(const nlohmann::json& j, std::optional<T>& value) {
    if (j.is_null()) {
      value.reset();
    } else {
      value = j.get<T>();
    }
  }
};

namespace navcal::tools {

/// `value` * `scale` when that is finite, else nullopt: report figures are never NaN or inf.
inline std::optional<double> Finite(double value, double scale = 1.0) {
  const double v = value * scale;
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

/// The same for a figure that may be missing already.
inline std::optional<double> Finite(const std::optional<double>& value, double scale = 1.0) {
  return value ? Finite(*value, scale) : std::nullopt;
}

/// A note: nullopt when empty (written as null).
inline std::optional<std::string> NoteOrNull(const std::string& text) {
  return text.empty() ? std::nullopt : std::optional<std::string>(text);
}

}  // namespace navcal::tools
