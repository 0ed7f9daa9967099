// The launcher `navcal` and `navcal-all` are one command: the launcher lists every subcommand
// navcal-all has (one command table), hands each of them over, and runs the light ones itself.
#include <array>
#include <cstdio>
#include <memory>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/tools/navcal_process.hpp"

namespace {

const std::string kTools = std::string(NAVCAL_BINARY_DIR) + "/tools/";

std::string Output(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen((command + " 2>&1").c_str(), "r"), ::pclose);
  std::string out;
  std::array<char, 4096> buffer{};
  while (pipe && std::fgets(buffer.data(), buffer.size(), pipe.get())) out += buffer.data();
  return out;
}

// The names under "Subcommands:" of a --help text.
std::set<std::string> Subcommands(const std::string& help) {
  std::set<std::string> names;
  std::istringstream in(help.substr(help.find("Subcommands:")));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string name;
    if (line.rfind("  ", 0) == 0 && words >> name) names.insert(name);
  }
  return names;
}

TEST(Launcher, ListsExactlyTheSubcommandsOfNavcalAll) {
  const auto launcher = Subcommands(Output(kTools + "navcal --help"));
  const auto all = Subcommands(Output(kTools + "navcal-all --help"));
  EXPECT_GE(all.size(), 15u);
  EXPECT_EQ(launcher, all);
}

TEST(Launcher, HandsEverySubcommandOverWithItsHelp) {
  // 2 × 17 starts of the big binary, a second each under the sanitizers, for a check of the command
  // table that the Release run makes; the handover itself runs under the sanitizers in every
  // end-to-end test (they call the launcher).
  if (navcal::test::kSanitized) GTEST_SKIP() << "the command table is checked in the Release run";
  for (const auto& name : Subcommands(Output(kTools + "navcal-all --help"))) {
    EXPECT_EQ(Output(kTools + "navcal " + name + " --help"), Output(kTools + "navcal-all " + name + " --help")) << name;
  }
}

TEST(Launcher, BadUsageIsExitTwoWithOneLine) {
  EXPECT_EQ(::system((kTools + "navcal no-such-command > /dev/null 2>&1").c_str()) >> 8, 2);
  EXPECT_EQ(::system((kTools + "navcal calibrate > /dev/null 2>&1").c_str()) >> 8, 2);  // --points missing
}

}  // namespace
