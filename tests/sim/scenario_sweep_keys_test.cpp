// The scenario keys that sweeps vary and that have no other home: scene.glare_level,
// calibration.grid, camera.tilt_deg / tilt_azimuth_deg; and loading a scenario from a YAML tree.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "sim/camera/camera_model.hpp"
#include "sim/scenario/scenario.hpp"
#include "tests/sim/scenario_text.hpp"

namespace navcal::sim {
namespace {

Scenario LoadInline(const std::string& text) { return LoadScenario(YAML::Load(text), "inline.yaml"); }
std::string SweepKeysLoadError(const std::string& text) { return test::ScenarioError("sweep_keys_test", text); }

TEST(ScenarioSweepKeys, GlareLevelScalesEveryLamp) {
  const Scenario plain = LoadInline("name: a\n");
  const Scenario bright = LoadInline("scene: {glare_level: 3}\n");
  ASSERT_EQ(plain.scene.lamps.size(), bright.scene.lamps.size());
  for (std::size_t i = 0; i < plain.scene.lamps.size(); ++i)
    EXPECT_DOUBLE_EQ(bright.scene.lamps[i].glare, 3.0 * plain.scene.lamps[i].glare);
  const Scenario listed = LoadInline("scene:\n  lamps: [{glare: 0.5}]\n  glare_level: 2\n");
  ASSERT_EQ(listed.scene.lamps.size(), 1u);
  EXPECT_DOUBLE_EQ(listed.scene.lamps[0].glare, 1.0);
  EXPECT_NE(SweepKeysLoadError("scene: {glare_level: -1}\n").find("scene.glare_level"), std::string::npos);
}

TEST(ScenarioSweepKeys, GridSpreadsColumnsAndRowsOverTheReferenceBox) {
  const Scenario s = LoadInline("calibration: {grid: 8x5}\n");
  ASSERT_EQ(s.calibration.reference_x_mm.size(), 8u);
  ASSERT_EQ(s.calibration.reference_y_mm.size(), 5u);
  EXPECT_DOUBLE_EQ(s.calibration.reference_x_mm.front(), 330.0);
  EXPECT_DOUBLE_EQ(s.calibration.reference_x_mm.back(), 1915.0);
  EXPECT_DOUBLE_EQ(s.calibration.reference_y_mm.front(), 472.0);
  EXPECT_DOUBLE_EQ(s.calibration.reference_y_mm.back(), 1259.0);
  // The paper's columns are evenly spaced: 6x3 keeps them.
  const Scenario paper = LoadInline("calibration: {grid: 6x3}\n");
  EXPECT_EQ(paper.calibration.reference_x_mm, CalibrationProcedureConfig{}.reference_x_mm);
  const Scenario box = LoadInline("calibration: {reference_x_mm: [0, 1000], reference_y_mm: [0, 500], grid: 3x2}\n");
  EXPECT_EQ(box.calibration.reference_x_mm, (std::vector<double>{0, 500, 1000}));
  for (const char* bad : {"6by3", "1x3", "6x", "6x3x2", "101x2"}) {
    const std::string e = SweepKeysLoadError(std::string("calibration: {grid: ") + bad + "}\n");
    EXPECT_NE(e.find("calibration.grid"), std::string::npos) << bad << ": " << e;
  }
}

TEST(ScenarioSweepKeys, TiltIsTheAngleOfTheOpticalAxisFromTheVertical) {
  for (const double azimuth : {0.0, 30.0, 90.0, -135.0}) {
    const Scenario s =
        LoadInline("camera: {yaw_deg: 10, tilt_deg: 5, tilt_azimuth_deg: " + std::to_string(azimuth) + "}\n");
    const CameraModel model(s.camera);
    const cv::Vec3d axis = model.floor_from_camera() * cv::Vec3d(0, 0, 1);
    EXPECT_NEAR(std::acos(-axis[2]) * 180.0 / std::numbers::pi, 5.0, 1e-9) << azimuth;
  }
  const Scenario pitch = LoadInline("camera: {tilt_deg: 2}\n");
  EXPECT_NEAR(pitch.camera.pitch_deg, 2.0, 1e-12);
  EXPECT_NEAR(pitch.camera.roll_deg, 0.0, 1e-12);
  EXPECT_NE(SweepKeysLoadError("camera: {tilt_deg: 2, pitch_deg: 1}\n").find("tilt_deg"), std::string::npos);
  EXPECT_NE(SweepKeysLoadError("camera: {tilt_azimuth_deg: 20}\n").find("tilt_azimuth_deg"), std::string::npos);
  EXPECT_NE(SweepKeysLoadError("camera: {tilt_deg: 40}\n").find("camera.tilt_deg"), std::string::npos);
}

TEST(ScenarioSweepKeys, ATreeLoadsLikeItsFileAndErrorsNameTheGivenFile) {
  const Scenario s = LoadInline("name: t\ncamera: {k1: -0.1}\n");
  EXPECT_EQ(s.name, "t");
  EXPECT_DOUBLE_EQ(s.camera.lens.k1, -0.1);
  try {
    LoadInline("camera:\n  k9: 1\n");
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("inline.yaml:2: unknown key 'camera.k9'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace navcal::sim
