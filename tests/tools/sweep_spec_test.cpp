// Sweep files: axis expansion, job seeds, path and value validation, the frozen copy.
#include "tools/sweep/sweep_spec.hpp"

#include "tools/sweep/sweep_results.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "core/base/error.hpp"

namespace navcal::tools {
namespace {

namespace fs = std::filesystem;

std::string WriteSweep(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("navcal_sweep_spec_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

const std::string kQuick = "scenario: " + std::string(NAVCAL_SOURCE_DIR) + "/scenarios/quick.yaml\n";

std::string SweepError(const std::string& text, const std::string& name = "bad.yaml") {
  try {
    LoadSweepSpec(WriteSweep(name, text));
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SweepSpec, AxesExpandFirstSlowestAndSeedsFastest) {
  const SweepSpec spec = LoadSweepSpec(WriteSweep("expand.yaml", kQuick + "seed: 5\nseeds: 2\n"
                                                                          "axes:\n"
                                                                          "  camera.k1: [-0.1, -0.2, -0.3]\n"
                                                                          "  detector.threshold: [auto, 200]\n"));
  ASSERT_EQ(spec.axes.size(), 2u);
  EXPECT_EQ(spec.axes[0].path, "camera.k1");
  EXPECT_EQ(spec.axes[1].labels, (std::vector<std::string>{"auto", "200"}));
  EXPECT_EQ(spec.Combinations(), 6u);
  ASSERT_EQ(spec.JobCount(), 12u);
  const SweepJob j7 = SweepJobAt(spec, 7);  // combination 3 = (k1 #1, threshold #1), replicate 1
  EXPECT_EQ(j7.id, "0007");
  EXPECT_EQ(j7.replicate, 1);
  EXPECT_EQ(j7.value_index, (std::vector<std::size_t>{1, 1}));
  const sim::Scenario s = SweepJobScenario(spec, j7);
  EXPECT_DOUBLE_EQ(s.camera.lens.k1, -0.2);
  EXPECT_FALSE(s.detector.auto_threshold);
  EXPECT_EQ(s.detector.threshold, 200);
  EXPECT_EQ(s.seed, j7.seed);
  EXPECT_EQ(s.calibration.frames, 3) << "the base scenario's own values stay";
  // Seeds: one per replicate, the same in every combination (paired comparison), and a
  // function of the sweep seed only.
  for (std::size_t i = 0; i < spec.JobCount(); ++i) {
    EXPECT_EQ(SweepJobAt(spec, i).seed, SweepJobAt(spec, i % 2).seed) << i;
  }
  EXPECT_NE(SweepJobAt(spec, 0).seed, SweepJobAt(spec, 1).seed);
  const SweepSpec other = LoadSweepSpec(WriteSweep("expand2.yaml", kQuick + "seed: 6\nseeds: 2\n"));
  EXPECT_NE(SweepJobAt(other, 0).seed, SweepJobAt(spec, 0).seed);
}

TEST(SweepSpec, EveryIssueExampleKeyIsAScenarioKey) {
  const SweepSpec spec = LoadSweepSpec(WriteSweep("keys.yaml", kQuick + "axes:\n"
                                                                        "  camera.k1: [-0.1]\n"
                                                                        "  camera.tilt_deg: [0, 2]\n"
                                                                        "  scene.glare_level: [1, 4]\n"
                                                                        "  detector.threshold: [auto, 180]\n"
                                                                        "  calibration.order: [1, auto]\n"
                                                                        "  calibration.grid: [6x3, 8x5]\n"));
  EXPECT_EQ(spec.JobCount(), 32u);
  const sim::Scenario last = SweepJobScenario(spec, SweepJobAt(spec, 31));
  EXPECT_EQ(last.calibration.reference_x_mm.size(), 8u);
  EXPECT_EQ(last.calibration.order, 0);
  EXPECT_NEAR(last.camera.pitch_deg, 2.0, 1e-12);
}

TEST(SweepSpec, AnUnknownPathIsNamedWithTheSweepFileAndLine) {
  const std::string e =
      SweepError(kQuick + "axes:\n  camera.k1: [-0.1]\n  camera.distortion.k1: [-0.1, -0.2]\n", "unknown.yaml");
  EXPECT_NE(e.find("unknown.yaml:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("camera.distortion"), std::string::npos) << e;
  EXPECT_NE(SweepError(kQuick + "axes:\n  calibration.frames.x: [1]\n").find("'calibration.frames' is a value"),
            std::string::npos);
  EXPECT_NE(SweepError(kQuick + "axes:\n  'camera..k1': [1]\n").find("not a scenario key path"), std::string::npos);
}

TEST(SweepSpec, AnOutOfRangeValueIsNamedBeforeAnythingRuns) {
  const std::string e = SweepError(kQuick + "axes:\n  camera.k1:\n    - -0.1\n    - 5\n", "range.yaml");
  EXPECT_NE(e.find("range.yaml:5: axis camera.k1 = 5: 5 is out of range"), std::string::npos) << e;
  EXPECT_NE(SweepError(kQuick + "axes:\n  detector.threshold: [auto, 300]\n").find("detector.threshold = 300"),
            std::string::npos);
  EXPECT_NE(SweepError(kQuick + "axes:\n  calibration.order: [1, 9]\n").find("calibration.order = 9"),
            std::string::npos);
  EXPECT_NE(SweepError(kQuick + "axes:\n  calibration.grid: [6x3, 1x1]\n").find("calibration.grid = 1x1"),
            std::string::npos);
}

TEST(SweepSpec, TheSweepFileItselfIsChecked) {
  EXPECT_NE(SweepError(kQuick + "seedz: 3\n").find("unknown key 'seedz'"), std::string::npos);
  EXPECT_NE(SweepError(kQuick + "seeds: 0\n").find("seeds"), std::string::npos);
  EXPECT_NE(SweepError(kQuick + "metrics: speed\n").find("metrics"), std::string::npos);
  EXPECT_NE(SweepError("seeds: 2\n").find("scenario"), std::string::npos);
  // The line of the sweep file that names the missing scenario, then the file it looked for.
  EXPECT_NE(SweepError("scenario: nope.yaml\n").find(":1: scenario: no such file "), std::string::npos);
  EXPECT_NE(SweepError("scenario: nope.yaml\n").find("nope.yaml"), std::string::npos);
  EXPECT_NE(SweepError(kQuick + "axes:\n  camera.k1: []\n").find("non-empty list"), std::string::npos);
  EXPECT_NE(SweepError(kQuick + "axes:\n  camera.k1: [-0.1, -0.1]\n").find("twice"), std::string::npos);
  EXPECT_NE(SweepError(kQuick + "axes:\n  seed: [1, 2]\n").find("seed"), std::string::npos);
  EXPECT_NE(SweepError(kQuick + "axes:\n  camera: [{k1: 0}]\n  camera.k2: [0]\n").find("overlaps"), std::string::npos);
  EXPECT_NE(SweepError(kQuick + "axes: {camera.k1: [-0.1]\n").find("syntax"), std::string::npos);
}

TEST(SweepSpec, ACombinationTheReaderRejectsIsNamed) {
  // Each value is fine alone; together the exposure is longer than a frame.
  const std::string e = SweepError(kQuick + "axes:\n  sensor.fps: [25, 100]\n  sensor.exposure_s: [0.004, 0.02]\n");
  EXPECT_NE(e.find("the combination sensor.fps = 100, sensor.exposure_s = 0.02"), std::string::npos) << e;
}

TEST(SweepSpec, AnAxisReachesIntoOneEntryOfTheRobotsList) {
  // group_3.yaml: three robots; robots[1] is the second entry (id 2, e_d 0.9985, start heading 90).
  const std::string group = "scenario: " + std::string(NAVCAL_SOURCE_DIR) + "/scenarios/group_3.yaml\n";
  const SweepSpec spec =
      LoadSweepSpec(WriteSweep("group.yaml", group + "axes:\n"
                                                     "  robots[1].wheels.e_d: [1.0, 1.003]\n"
                                                     "  robots[2].drive.start_heading_deg: [-90, 0]\n"
                                                     "  robot.radio.loss_probability: [0.0, 0.1]\n"));
  ASSERT_EQ(spec.JobCount(), 8u);
  const sim::Scenario s = SweepJobScenario(spec, SweepJobAt(spec, 7));  // the last value of every axis
  ASSERT_EQ(s.robots.size(), 3u);
  EXPECT_EQ(s.robots[1].id, 2);
  EXPECT_DOUBLE_EQ(s.robots[1].robot.wheels.e_d, 1.003);
  EXPECT_DOUBLE_EQ(s.robots[0].robot.wheels.e_d, 1.0012) << "the other entries keep their own values";
  EXPECT_DOUBLE_EQ(s.robots[2].robot.wheels.e_d, 1.0005);
  EXPECT_DOUBLE_EQ(s.robots[2].drive.start_heading_deg, 0.0);
  EXPECT_DOUBLE_EQ(s.robots[1].drive.start_heading_deg, 90.0);
  // robot: is under every entry: an axis there reaches all of them.
  for (const auto& r : s.robots) EXPECT_DOUBLE_EQ(r.robot.radio.loss_probability, 0.1) << r.id;
  // An entry the list does not have, a list where there is none, an index on a value: one line each.
  EXPECT_NE(SweepError(group + "axes:\n  robots[3].wheels.e_d: [1.0]\n").find("'robots' has 3 entries: no entry [3]"),
            std::string::npos);
  EXPECT_NE(SweepError(kQuick + "axes:\n  robots[0].wheels.e_d: [1.0]\n").find("'robots' is not a list"),
            std::string::npos);
  EXPECT_NE(SweepError(group + "axes:\n  robots[1].wheels.e_dd: [1.0]\n").find("e_dd"), std::string::npos);
  EXPECT_NE(SweepError(group + "axes:\n  robots[1].wheels.e_d: [5]\n").find("robots[1].wheels.e_d = 5"),
            std::string::npos);
  for (const char* bad : {"robots[].wheels.e_d", "robots[x].wheels.e_d", "robots[1]].e_d", "robots[12345].e_d"})
    EXPECT_NE(SweepError(group + "axes:\n  '" + std::string(bad) + "': [1.0]\n").find("not a scenario key path"),
              std::string::npos)
        << bad;
  EXPECT_NE(SweepError(group + "axes:\n  robots: [[]]\n  robots[1].wheels.e_d: [1.0]\n").find("overlaps"),
            std::string::npos);
}

TEST(SweepSpec, AGroupsDriftSweepHasEachRobotsColumns) {
  const std::string group = "scenario: " + std::string(NAVCAL_SOURCE_DIR) + "/scenarios/group_3.yaml\n";
  const SweepSpec spec = LoadSweepSpec(
      WriteSweep("group_drift.yaml", group + "metrics: drift\naxes:\n  robots[1].wheels.e_d: [1.0, 1.003]\n"));
  SweepResults results;
  results.jobs.resize(spec.JobCount());
  for (std::size_t i = 0; i < spec.JobCount(); ++i) {
    SweepJobResult r;
    r.id = SweepJobAt(spec, i).id;
    r.index = i;
    r.metrics.drift_rate_mm_per_m = 2.5;
    r.metrics.robots = {{1, 2.5, 2.25, 0.25}, {3, 9.0, std::nullopt, std::nullopt}};  // robot 2 not evaluated
    results.jobs[i] = r;
  }
  const std::string csv = ResultsCsv(spec, results);
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_NE(header.find(",drift_error_mm_per_m,robot_1_drift_rate_mm_per_m,robot_1_drift_truth_mm_per_m,"
                        "robot_1_drift_error_mm_per_m,robot_2_drift_rate_mm_per_m,"),
            std::string::npos)
      << header;
  EXPECT_TRUE(header.ends_with(",robot_3_drift_error_mm_per_m,note")) << header;
  const std::string row = csv.substr(header.size() + 1, csv.find('\n', header.size() + 1) - header.size() - 1);
  EXPECT_TRUE(row.ends_with(",2.5000,2.2500,0.2500,,,,9.0000,,,")) << row;
  // A single robot's sweep has no robot columns.
  const SweepSpec single = LoadSweepSpec(WriteSweep("single_drift.yaml", kQuick + "metrics: drift\n"));
  SweepResults none;
  none.jobs.resize(single.JobCount());
  EXPECT_EQ(ResultsCsv(single, none).find("robot_"), std::string::npos);
}

TEST(SweepSpec, TheFrozenCopyIsSelfContainedAndStable) {
  const SweepSpec spec =
      LoadSweepSpec(WriteSweep("freeze.yaml", kQuick + "name: f\nseeds: 2\n"
                                                       "axes:\n"
                                                       "  detector.threshold: [auto, 200]\n"
                                                       "  calibration.reference_x_mm: [[330, 1915]]\n"));
  const std::string text = FrozenSweepText(spec);
  const fs::path dir = fs::temp_directory_path() / ("navcal_sweep_spec_test_frozen_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "sweep.yaml") << text;
  const SweepSpec frozen = LoadSweepSpec((dir / "sweep.yaml").string());
  EXPECT_EQ(FrozenSweepText(frozen), text);
  EXPECT_EQ(frozen.base_file, spec.base_file);
  ASSERT_EQ(frozen.JobCount(), spec.JobCount());
  for (std::size_t i = 0; i < spec.JobCount(); ++i) {
    const sim::Scenario a = SweepJobScenario(spec, SweepJobAt(spec, i));
    const sim::Scenario b = SweepJobScenario(frozen, SweepJobAt(frozen, i));
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.detector.threshold, b.detector.threshold);
    EXPECT_EQ(a.calibration.reference_x_mm, b.calibration.reference_x_mm);
    EXPECT_EQ(a.drive.route_x_mm, b.drive.route_x_mm);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace navcal::tools
