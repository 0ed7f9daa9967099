#include "sim/scenario/scenario.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/base/error.hpp"
#include "tests/sim/scenario_text.hpp"

namespace navcal::sim {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  return test::WriteScenario("scenario_test", name, text);
}
std::string LoadError(const std::string& text) { return test::ScenarioError("scenario_test", text); }

TEST(Scenario, DefaultsHoldForAnEmptyFile) {
  const Scenario s = LoadScenario(WriteTemp("empty.yaml", "name: x\n"));
  EXPECT_EQ(s.name, "x");
  EXPECT_DOUBLE_EQ(s.camera.height_mm, CameraConfig{}.height_mm);
}

TEST(Scenario, UnknownKeyIsNamedWithItsLine) {
  const std::string e = LoadError("camera:\n  heigth_mm: 2644\n");
  EXPECT_NE(e.find(":2:"), std::string::npos) << e;
  EXPECT_NE(e.find("camera.heigth_mm"), std::string::npos) << e;
}

TEST(Scenario, OutOfRangeAndSyntaxErrorsAreInputErrors) {
  EXPECT_NE(LoadError("camera:\n  height_mm: -5\n").find("camera.height_mm"), std::string::npos);
  EXPECT_NE(LoadError("camera: {height_mm: 2644\n").find("syntax"), std::string::npos);
  EXPECT_NE(LoadError("seed: -3\n").find("seed"), std::string::npos);
}

TEST(Scenario, EveryScenarioFileLoads) {
  const std::filesystem::path dir = std::filesystem::path(NAVCAL_SOURCE_DIR) / "scenarios";
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(LoadScenario(entry.path().string()));
  }
}

}  // namespace
}  // namespace navcal::sim
