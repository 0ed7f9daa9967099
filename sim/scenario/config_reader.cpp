#include "sim/scenario/config_reader.hpp"

#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>

#include "core/base/csv.hpp"
#include "core/base/error.hpp"

namespace navcal::sim {

ConfigNode::ConfigNode(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    throw core::InputError(file_ + ":" + std::to_string(node_.Mark().line + 1) + ": " +
                           (path_.empty() ? std::string("the file") : path_) + " must be a mapping of keys");
  }
}

std::string ConfigNode::KeyPath(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

int ConfigNode::LineOf(const char* key) const {
  if (node_ && node_.IsMap()) {
    for (const auto& entry : node_) {
      if (entry.first.IsScalar() && entry.first.Scalar() == key) return entry.first.Mark().line + 1;
    }
  }
  return node_ ? node_.Mark().line + 1 : 0;
}

void ConfigNode::Fail(const char* key, const std::string& what) const {
  const int line = LineOf(key);
  throw core::InputError(file_ + (line > 0 ? ":" + std::to_string(line) : "") + ": " + KeyPath(key) + ": " + what);
}

// Looks a key up by iterating: yaml-cpp's operator[] on a map may insert the key it looks for.
std::optional<YAML::Node> ConfigNode::Find(const char* key) const {
  if (!node_ || !node_.IsMap()) return std::nullopt;
  for (const auto& entry : node_) {
    if (entry.first.IsScalar() && entry.first.Scalar() == key) return entry.second;
  }
  return std::nullopt;
}

bool ConfigNode::Has(const char* key) const { return Find(key).has_value(); }

YAML::Node ConfigNode::Get(const char* key) {
  read_.insert(key);
  if (auto n = Find(key)) return *n;
  return YAML::Node(YAML::NodeType::Undefined);
}

void ConfigNode::Number(const char* key, double& value, double min, double max) {
  const YAML::Node n = Get(key);
  if (!n) return;
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) Fail(key, "expected a number");
  if (v < min || v > max) {
    std::ostringstream what;
    what << v << " is out of range [" << min << ", " << max << "]";
    Fail(key, what.str());
  }
  value = v;
}

void ConfigNode::Integer(const char* key, int& value, int min, int max) {
  const YAML::Node n = Get(key);
  if (!n) return;
  long long v = 0;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) Fail(key, "expected an integer");
  if (v < min || v > max) {
    Fail(key, std::to_string(v) + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  value = static_cast<int>(v);
}

void ConfigNode::Unsigned(const char* key, std::uint64_t& value) {
  const YAML::Node n = Get(key);
  if (!n) return;
  unsigned long long v = 0;
  if (!n.IsScalar() || n.Scalar().starts_with("-") || !YAML::convert<unsigned long long>::decode(n, v)) {
    Fail(key, "expected a non-negative integer");
  }
  value = v;
}

void ConfigNode::Bool(const char* key, bool& value) {
  const YAML::Node n = Get(key);
  if (!n) return;
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) Fail(key, "expected true or false");
  value = v;
}

void ConfigNode::String(const char* key, std::string& value) {
  const YAML::Node n = Get(key);
  if (!n) return;
  if (!n.IsScalar()) Fail(key, "expected a string");
  value = n.Scalar();
}

void ConfigNode::Choice(const char* key, std::string& value, const std::vector<std::string>& choices) {
  std::string v = value;
  String(key, v);
  for (const auto& c : choices) {
    if (c == v) {
      value = v;
      return;
    }
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  Fail(key, "'" + v + "' is not one of " + list);
}

void ConfigNode::Numbers(const char* key, std::vector<double>& values, std::size_t length, double min, double max) {
  const YAML::Node n = Get(key);
  if (!n) return;
  if (!n.IsSequence()) Fail(key, "expected a list of numbers");
  if (length != 0 && n.size() != length) Fail(key, "expected " + std::to_string(length) + " numbers");
  std::vector<double> out;
  for (const auto& item : n) {
    double v = 0.0;
    if (!item.IsScalar() || !YAML::convert<double>::decode(item, v) || !std::isfinite(v)) Fail(key, "expected numbers");
    if (v < min || v > max) Fail(key, "a value is out of range");
    out.push_back(v);
  }
  values = std::move(out);
}

ConfigNode ConfigNode::Child(const char* key) { return ConfigNode(Get(key), file_, KeyPath(key)); }

std::vector<ConfigNode> ConfigNode::Children(const char* key) {
  const YAML::Node n = Get(key);
  std::vector<ConfigNode> out;
  if (!n) return out;
  if (!n.IsSequence()) Fail(key, "expected a list");
  for (std::size_t i = 0; i < n.size(); ++i) {
    out.emplace_back(n[i], file_, KeyPath(key) + "[" + std::to_string(i) + "]");
  }
  return out;
}

YAML::Node ConfigNode::Raw(const char* key) { return Get(key); }

void ConfigNode::Finish() const {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& entry : node_) {
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : "?";
    if (!read_.contains(key)) {
      throw core::InputError(file_ + ":" + std::to_string(entry.first.Mark().line + 1) + ": unknown key '" +
                             (path_.empty() ? key : path_ + "." + key) + "'");
    }
  }
}

YAML::Node LoadYamlFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw core::InputError(path + ": no such file");
  return ParseYamlText(core::ReadTextFile(path), path);
}

YAML::Node ParseYamlText(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(std::string(core::StripBom(text)));
  } catch (const YAML::Exception& e) {
    throw core::InputError(source + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
}

}  // namespace navcal::sim
