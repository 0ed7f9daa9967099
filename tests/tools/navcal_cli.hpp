#pragma once
// The navcal binary run from a test as a user runs it (std::system), and its JSON read back: the
// end-to-end tests' two steps.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/wait.h>

#include <nlohmann/json.hpp>

namespace navcal::test {

/// `navcal ARGS` with stdout and stderr appended to `log`; its exit status (-1: no normal exit).
inline int RunNavcal(const std::string& args, const std::filesystem::path& log) {
  const std::string navcal = std::string(NAVCAL_BINARY_DIR) + "/tools/navcal";
  const int status = std::system((navcal + " " + args + " >>" + log.string() + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// A JSON file (a report.json), parsed; throws nlohmann's exception on a bad file.
inline nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

}  // namespace navcal::test
