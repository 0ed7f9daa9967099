#include "tools/sweep/sweep_spec.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "core/base/error.hpp"
#include "sim/base/random.hpp"
#include "sim/scenario/config_reader.hpp"

namespace navcal::tools {
namespace {

constexpr std::size_t kMaxJobs = 10'000'000;

std::vector<std::string> Split(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

// One part of a key path: a key, and the index of a list entry when it is written `key[K]`
// (`robots[1]`: the second entry of robots:, counting from 0 as scenarios/README.md does).
struct PathPart {
  std::string key;
  std::optional<std::size_t> index;
};

// The part, or nothing when it is not a key of letters, digits and '_' with at most one `[K]`
// (K of at most 4 digits).
std::optional<PathPart> ParsePart(const std::string& text) {
  const std::size_t open = text.find('[');
  PathPart part{text.substr(0, open), std::nullopt};
  if (part.key.empty()) return std::nullopt;
  for (const char c : part.key) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return std::nullopt;
  }
  if (open == std::string::npos) return part;
  const std::string digits = text.substr(open + 1, text.size() - open - 2);
  if (text.back() != ']' || digits.empty() || digits.size() > 4) return std::nullopt;
  for (const char c : digits) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
  }
  part.index = std::stoul(digits);
  return part;
}

bool ValidPath(const std::string& path) {
  for (const std::string& part : Split(path)) {
    if (!ParsePart(part)) return false;
  }
  return true;
}

std::string Label(const YAML::Node& value) {
  if (value.IsScalar()) return value.Scalar();
  if (value.IsNull()) return "null";
  YAML::Emitter out;
  out << YAML::Flow << value;
  return out.c_str();
}

// The entry `index` of the list `node` (`walked` names it in messages); throws a plain message
// when there is no such entry: a sweep changes the entries of a list, it never adds one.
YAML::Node ListEntry(YAML::Node node, const std::string& walked, std::size_t index) {
  if (!node.IsSequence()) throw core::InputError("'" + walked + "' is not a list in the base scenario");
  if (index >= node.size()) {
    throw core::InputError("'" + walked + "' has " + std::to_string(node.size()) + " entries: no entry [" +
                           std::to_string(index) + "] (they count from 0)");
  }
  return node[index];
}

// Sets `path` of the tree to `value`, creating the sections on the way (but not list entries).
// Throws a plain message (the caller adds where it came from).
void Apply(YAML::Node root, const std::string& path, const YAML::Node& value) {
  std::vector<PathPart> parts;
  for (const std::string& text : Split(path)) parts.push_back(*ParsePart(text));
  // Node handles are rebound with reset(): assigning one Node to another would copy the data.
  YAML::Node node(root);
  std::string walked;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const PathPart& part = parts[i];
    const bool last = i + 1 == parts.size();
    walked += (walked.empty() ? "" : ".") + part.key;
    if (last && !part.index) {
      node[part.key] = YAML::Clone(value);
      return;
    }
    YAML::Node child = node[part.key];
    if (part.index) {
      YAML::Node list(child);
      child.reset(ListEntry(list, walked, *part.index));
      walked += fmt::format("[{}]", *part.index);
      if (last) {
        list[*part.index] = YAML::Clone(value);
        return;
      }
    }
    if (!child.IsDefined() || child.IsNull()) {
      if (part.index) throw core::InputError("'" + walked + "' is empty in the base scenario");
      node[part.key] = YAML::Node(YAML::NodeType::Map);
      child.reset(node[part.key]);
    } else if (!child.IsMap()) {
      throw core::InputError("'" + walked + "' is a value, not a section");
    }
    node.reset(child);
  }
}

// The message of a scenario-reader error without its "FILE:LINE: " prefix (the file is the
// sweep's own label, its line one of the base tree's).
std::string WithoutLocation(const std::string& message, const std::string& file, const std::string& path) {
  std::string rest = message;
  if (rest.starts_with(file + ":")) {
    std::size_t i = file.size() + 1;
    while (i < rest.size() && std::isdigit(static_cast<unsigned char>(rest[i]))) ++i;
    if (rest.compare(i, 1, ":") == 0) ++i;
    while (i < rest.size() && rest[i] == ' ') ++i;
    rest = rest.substr(i);
  }
  if (rest.starts_with(path + ": ")) rest = rest.substr(path.size() + 2);
  return rest;
}

YAML::Node Applied(const SweepSpec& spec, const std::vector<std::size_t>& value_index) {
  YAML::Node tree = YAML::Clone(spec.base);
  for (std::size_t a = 0; a < spec.axes.size(); ++a)
    Apply(tree, spec.axes[a].path, spec.axes[a].values[value_index[a]]);
  return tree;
}

void ReadAxes(sim::ConfigNode& root, SweepSpec& spec) {
  const YAML::Node axes = root.Raw("axes");
  if (!axes || axes.IsNull()) return;
  if (!axes.IsMap()) root.Fail("axes", "expected a mapping of scenario key paths to lists of values");
  const auto fail = [&spec](int line, const std::string& what) {
    throw core::InputError(spec.file + ":" + std::to_string(line) + ": " + what);
  };
  for (const auto& entry : axes) {
    SweepAxis axis;
    axis.line = entry.first.Mark().line + 1;
    axis.path = entry.first.IsScalar() ? entry.first.Scalar() : "";
    if (!ValidPath(axis.path))
      fail(axis.line, "axes: '" + axis.path + "' is not a scenario key path like camera.k1 or robots[1].wheels.e_d");
    if (axis.path == "seed" || axis.path == "name") {
      fail(axis.line, "axes: " + axis.path + ": set by the sweep for every job (use seed: and seeds:)");
    }
    for (const SweepAxis& other : spec.axes) {
      if (other.path == axis.path) fail(axis.line, "axes: " + axis.path + ": given twice");
      const auto inside = [](const std::string& path, const std::string& section) {
        return path.starts_with(section + ".") || path.starts_with(section + "[");
      };
      if (inside(axis.path, other.path) || inside(other.path, axis.path)) {
        fail(axis.line, "axes: " + axis.path + ": overlaps axis " + other.path);
      }
    }
    if (!entry.second.IsSequence() || entry.second.size() == 0) {
      fail(axis.line, "axes: " + axis.path + ": expected a non-empty list of values");
    }
    for (const auto& value : entry.second) {
      const std::string label = Label(value);
      if (std::find(axis.labels.begin(), axis.labels.end(), label) != axis.labels.end()) {
        fail(value.Mark().line + 1, "axes: " + axis.path + ": value " + label + " appears twice");
      }
      axis.values.push_back(value);
      axis.labels.push_back(label);
    }
    spec.axes.push_back(std::move(axis));
  }
}

// Every value of every axis applied alone to the base, then (optionally) every combination.
void CheckAxes(const SweepSpec& spec, bool check_combinations) {
  const std::vector<std::size_t> none(spec.axes.size(), 0);
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    const SweepAxis& axis = spec.axes[a];
    for (std::size_t v = 0; v < axis.values.size(); ++v) {
      const std::string where = spec.file + ":" + std::to_string(std::max(axis.values[v].Mark().line + 1, axis.line)) +
                                ": axis " + axis.path + " = " + axis.labels[v] + ": ";
      try {
        YAML::Node tree = YAML::Clone(spec.base);
        Apply(tree, axis.path, axis.values[v]);
        sim::LoadScenario(tree, spec.file);
      } catch (const core::InputError& e) {
        throw core::InputError(where + WithoutLocation(e.what(), spec.file, axis.path));
      }
    }
  }
  if (!check_combinations || spec.axes.size() < 2) return;
  for (std::size_t c = 0; c < spec.Combinations(); ++c) {
    const SweepJob job = SweepJobAt(spec, c * static_cast<std::size_t>(spec.seeds));
    try {
      sim::LoadScenario(Applied(spec, job.value_index), spec.file);
    } catch (const core::InputError& e) {
      std::string values;
      for (std::size_t a = 0; a < spec.axes.size(); ++a) {
        values += (a ? ", " : "") + spec.axes[a].path + " = " + spec.axes[a].labels[job.value_index[a]];
      }
      throw core::InputError(spec.file + ":" + std::to_string(spec.axes.front().line) + ": axes: the combination " +
                             values + ": " + WithoutLocation(e.what(), spec.file, ""));
    }
  }
}

std::uint64_t ReplicateSeed(std::uint64_t sweep_seed, int replicate) {
  // 53 bits: exact in every JSON reader, short enough to retype into `navcal run --seed`.
  return sim::RandomStream(sweep_seed, "sweep.replicate." + std::to_string(replicate)).NextU64() >> 11;
}

}  // namespace

std::size_t SweepSpec::Combinations() const {
  std::size_t n = 1;
  for (const SweepAxis& axis : axes) n *= axis.values.size();
  return n;
}

SweepSpec LoadSweepSpec(const std::string& path, bool check_combinations) {
  namespace fs = std::filesystem;
  SweepSpec spec;
  spec.file = path;
  sim::ConfigNode root(sim::LoadYamlFile(path), path, "");
  spec.name = fs::path(path).stem().string();
  root.String("name", spec.name);
  std::string scenario;
  root.String("scenario", scenario);
  root.String("base_file", spec.base_file);
  if (scenario.empty() == !root.Has("base")) {
    root.Fail(scenario.empty() ? "scenario" : "base",
              "name the base scenario with `scenario: FILE` (relative to this file) or give it inline as `base:`, "
              "exactly one");
  }
  if (!scenario.empty()) {
    const fs::path file = (fs::absolute(path).parent_path() / scenario).lexically_normal();
    spec.base_file = file.string();
    if (!fs::is_regular_file(file)) root.Fail("scenario", "no such file " + spec.base_file);
    spec.base = sim::LoadYamlFile(spec.base_file);
    if (spec.base.IsNull()) spec.base = YAML::Node(YAML::NodeType::Map);
    sim::LoadScenario(spec.base, spec.base_file);
  } else {
    spec.base = YAML::Clone(root.Raw("base"));
    if (spec.base.IsNull()) spec.base = YAML::Node(YAML::NodeType::Map);
    if (!spec.base.IsMap()) root.Fail("base", "expected a scenario (a mapping of sections)");
    sim::LoadScenario(spec.base, path);
  }
  root.Unsigned("seed", spec.seed);
  root.Integer("seeds", spec.seeds, 1, 100000);
  std::string metrics = "calibration";
  root.Choice("metrics", metrics, {"calibration", "drift"});
  spec.metrics = metrics == "drift" ? SweepMetrics::kDrift : SweepMetrics::kCalibration;
  ReadAxes(root, spec);
  root.Finish();
  double jobs = static_cast<double>(spec.seeds);
  for (const SweepAxis& axis : spec.axes) jobs *= static_cast<double>(axis.values.size());
  if (jobs > static_cast<double>(kMaxJobs)) {
    root.Fail("axes", "the sweep has " + fmt::format("{:.0f}", jobs) + " jobs, more than " + std::to_string(kMaxJobs));
  }
  CheckAxes(spec, check_combinations);
  return spec;
}

SweepJob SweepJobAt(const SweepSpec& spec, std::size_t index) {
  SweepJob job;
  job.index = index;
  const std::size_t n = spec.JobCount();
  const std::size_t width = std::max<std::size_t>(4, std::to_string(n > 0 ? n - 1 : 0).size());
  job.id = std::to_string(index);
  job.id.insert(0, width - std::min(width, job.id.size()), '0');
  job.replicate = static_cast<int>(index % static_cast<std::size_t>(spec.seeds));
  std::size_t combination = index / static_cast<std::size_t>(spec.seeds);
  job.value_index.assign(spec.axes.size(), 0);
  for (std::size_t a = spec.axes.size(); a-- > 0;) {
    job.value_index[a] = combination % spec.axes[a].values.size();
    combination /= spec.axes[a].values.size();
  }
  job.seed = ReplicateSeed(spec.seed, job.replicate);
  return job;
}

sim::Scenario SweepJobScenario(const SweepSpec& spec, const SweepJob& job) {
  sim::Scenario scenario = sim::LoadScenario(Applied(spec, job.value_index), spec.file);
  scenario.seed = job.seed;
  scenario.name = spec.name + " job " + job.id;
  return scenario;
}

std::string FrozenSweepText(const SweepSpec& spec) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << spec.name;
  out << YAML::Key << "base_file" << YAML::Value << spec.base_file;
  out << YAML::Key << "seed" << YAML::Value << spec.seed;
  out << YAML::Key << "seeds" << YAML::Value << spec.seeds;
  out << YAML::Key << "metrics" << YAML::Value << (spec.metrics == SweepMetrics::kDrift ? "drift" : "calibration");
  out << YAML::Key << "axes" << YAML::Value << YAML::BeginMap;
  for (const SweepAxis& axis : spec.axes) {
    out << YAML::Key << axis.path << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const YAML::Node& value : axis.values) out << value;
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
  out << YAML::Key << "base" << YAML::Value << spec.base;
  out << YAML::EndMap;
  return "# navcal sweep, frozen: the base scenario inline, so that sweep-job and sweep-merge need only this "
         "folder.\n" +
         std::string(out.c_str()) + "\n";
}

}  // namespace navcal::tools
