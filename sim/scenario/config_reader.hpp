#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace navcal::sim {

/// A checked view of one YAML mapping of a scenario file. Fields are read into config structs
/// that already hold their defaults, so a file states only what differs. Every problem is a
/// core::InputError "FILE:LINE: path.to.key: what is wrong". `Finish()` rejects keys nobody read.
class ConfigNode {
 public:
  ConfigNode(YAML::Node node, std::string file, std::string path);

  /// Reads a number if the key is present, checking min <= value <= max.
  void Number(const char* key, double& value, double min, double max);
  void Integer(const char* key, int& value, int min, int max);
  void Unsigned(const char* key, std::uint64_t& value);
  void Bool(const char* key, bool& value);
  void String(const char* key, std::string& value);
  /// A string that must be one of `choices`.
  void Choice(const char* key, std::string& value, const std::vector<std::string>& choices);
  /// A list of numbers of a fixed length (or any length when `length` is 0).
  void Numbers(const char* key, std::vector<double>& values, std::size_t length, double min, double max);

  /// A nested mapping read by `fields(child)`, then finished (the visitor form of the config
  /// structs' XxxFields lists, shared with core::ConfigCheck).
  template <class Fields>
  void Section(const char* key, Fields&& fields) {
    ConfigNode child = Child(key);
    fields(child);
    child.Finish();
  }
  /// A list of mappings, if present, replaces `items`: each starts as `prototype`, is read by
  /// `fields(child, item)` and finished.
  template <class Item, class Fields>
  void Each(const char* key, std::vector<Item>& items, const Item& prototype, Fields&& fields) {
    if (!Has(key)) return;
    std::vector<Item> read;
    for (ConfigNode& child : Children(key)) {
      read.push_back(prototype);
      fields(child, read.back());
      child.Finish();
    }
    items = std::move(read);
  }
  /// A rule across fields: Fail(key, what) unless it holds.
  void Require(bool holds, const char* key, const std::string& what) {
    if (!holds) Fail(key, what);
  }

  bool Has(const char* key) const;
  /// A nested mapping (an empty one when absent). Call Finish() on it too.
  ConfigNode Child(const char* key);
  /// A nested sequence of mappings.
  std::vector<ConfigNode> Children(const char* key);
  /// The raw node of a key (for custom forms); marks it read.
  YAML::Node Raw(const char* key);

  /// Throws for the first key that was never read: "FILE:LINE: unknown key 'a.b'".
  void Finish() const;

  /// An InputError for this node's key, naming file, line and path.
  [[noreturn]] void Fail(const char* key, const std::string& what) const;
  const std::string& file() const { return file_; }
  std::string KeyPath(const char* key) const;

 private:
  YAML::Node Get(const char* key);
  std::optional<YAML::Node> Find(const char* key) const;
  int LineOf(const char* key) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> read_;
};

/// Loads a YAML file; a missing file or a syntax error is an InputError naming file and line.
YAML::Node LoadYamlFile(const std::string& path);
/// Parses YAML text (a UTF-8 byte-order mark is skipped, as by every navcal reader); a syntax
/// error is an InputError naming `source` and the line.
YAML::Node ParseYamlText(const std::string& text, const std::string& source);

}  // namespace navcal::sim
