#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "core/base/error.hpp"
#include "sim/scenario/scenario.hpp"

namespace navcal::test {

/// Writes scenario text to a file in the temp folder (names prefixed by `tag` and the process id:
/// CTest runs each test in its own process, several at once); returns its path.
inline std::string WriteScenario(const std::string& tag, const std::string& name, const std::string& text) {
  const auto path =
      std::filesystem::temp_directory_path() / ("navcal_" + tag + "_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << text;
  return path.string();
}

/// The InputError message LoadScenario gives for `text`, or "" when it loads.
inline std::string ScenarioError(const std::string& tag, const std::string& text) {
  try {
    sim::LoadScenario(WriteScenario(tag, "bad.yaml", text));
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace navcal::test
