#include "sim/scenario/scenario.hpp"

#include <algorithm>
#include <cctype>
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

// Every scenario file in scenarios/ (not the sweeps in its sub-folders), one test each, named
// after the file: it loads, every section passes its config's Validate(), and the drive starts
// and turns inside the field the robot drives in.
std::vector<std::string> ScenarioFiles() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(NAVCAL_SOURCE_DIR) / "scenarios"))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

class EveryScenarioFile : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryScenarioFile, LoadsValidatesAndDrivesInsideTheField) {
  const Scenario s = LoadScenario(GetParam());
  EXPECT_NO_THROW(s.robot.Validate());
  EXPECT_NO_THROW(s.camera.Validate());
  EXPECT_NO_THROW(s.scene.Validate());
  EXPECT_NO_THROW(s.sensor.Validate());
  EXPECT_NO_THROW(s.calibration.Validate());
  EXPECT_NO_THROW(s.drive.Validate());
  const double x_max = s.scene.field_length_mm, y_max = s.scene.field_width_mm;
  const auto inside = [&](double x, double y) { return x > 0.0 && x < x_max && y > 0.0 && y < y_max; };
  EXPECT_TRUE(inside(s.drive.start_mm[0], s.drive.start_mm[1]));
  for (std::size_t i = 0; i < s.drive.route_x_mm.size(); ++i)
    EXPECT_TRUE(inside(s.drive.route_x_mm[i], s.drive.route_y_mm[i])) << "waypoint " << i;
}

INSTANTIATE_TEST_SUITE_P(Scenarios, EveryScenarioFile, ::testing::ValuesIn(ScenarioFiles()),
                         [](const ::testing::TestParamInfo<std::string>& file) {
                           std::string name = std::filesystem::path(file.param).stem().string();
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

}  // namespace
}  // namespace navcal::sim
