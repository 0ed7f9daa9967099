#pragma once

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "core/base/error.hpp"

namespace navcal::core {

/// Checks the fields of a config struct against their ranges. A config lists its fields once,
/// in a function template `XxxFields(visitor, config)` beside the struct; its `Validate()` runs
/// that list with a ConfigCheck, and the scenario reader runs the same list with its file reader
/// (which has the same four calls), so every range is written once and a config built in code is
/// checked like one read from a file. The first bad field throws InputError
/// "path.to.key: VALUE is not in [MIN, MAX]".
class ConfigCheck {
 public:
  /// `path` prefixes every key in messages ("robot.wheels").
  explicit ConfigCheck(std::string path = {}) : path_(std::move(path)) {}

  void Number(const char* key, double value, double min, double max) const {
    if (!(std::isfinite(value) && value >= min && value <= max)) Fail(key, OutOfRange(value, min, max));
  }
  void Integer(const char* key, int value, int min, int max) const {
    if (value < min || value > max) Fail(key, OutOfRange(value, min, max));
  }
  void Bool(const char* /*key*/, bool /*value*/) const {}
  /// A list of numbers, each in range, of `length` values (any length when 0).
  void Numbers(const char* key, const std::vector<double>& values, std::size_t length, double min, double max) const {
    if (length != 0 && values.size() != length)
      Fail(key, "has " + std::to_string(values.size()) + " values, expected " + std::to_string(length));
    for (const double value : values)
      if (!(std::isfinite(value) && value >= min && value <= max)) Fail(key, OutOfRange(value, min, max));
  }
  /// A string that must be one of `choices`.
  void Choice(const char* key, const std::string& value, const std::vector<std::string>& choices) const {
    for (const auto& c : choices)
      if (value == c) return;
    Fail(key, "'" + value + "' is not one of the allowed values");
  }
  /// A nested struct: `fields(child)` with the key added to the path.
  template <class Fields>
  void Section(const char* key, Fields&& fields) const {
    ConfigCheck child(Path(key));
    fields(child);
  }
  /// A list of structs: `fields(child, item)` for each, keyed "key[i]" (`prototype` is what the
  /// file reader starts each item from; unused here).
  template <class Item, class Fields>
  void Each(const char* key, const std::vector<Item>& items, const Item& /*prototype*/, Fields&& fields) const {
    for (std::size_t i = 0; i < items.size(); ++i) {
      ConfigCheck child(Path(key) + "[" + std::to_string(i) + "]");
      fields(child, items[i]);
    }
  }
  /// A rule across fields; `what` says what the named field must be.
  void Require(bool holds, const char* key, const std::string& what) const {
    if (!holds) Fail(key, what);
  }

  [[noreturn]] void Fail(const char* key, const std::string& what) const { throw InputError(Path(key) + ": " + what); }
  std::string Path(const char* key) const { return path_.empty() ? std::string(key) : path_ + "." + key; }

 private:
  template <class T>
  static std::string OutOfRange(T value, T min, T max) {
    std::ostringstream out;
    out << value << " is not in [" << min << ", " << max << "]";
    return out.str();
  }
  std::string path_;
};

/// `config` after its Validate() (for constructors' member initialisers): whoever builds a
/// component from a config checks it, not only the file reader.
template <class Config>
const Config& Validated(const Config& config) {
  config.Validate();
  return config;
}

}  // namespace navcal::core
