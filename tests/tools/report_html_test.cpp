#include "tools/report/report_html.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "core/base/atomic_file.hpp"
#include "core/calibration/floor_calibration.hpp"
#include "core/evaluation/evaluation.hpp"
#include "core/evaluation/trajectory.hpp"
#include "sim/robot/robot_simulation.hpp"
#include "sim/scenario/scenario.hpp"
#include "tools/pipeline/simulation_run.hpp"
#include "tools/report/evaluation_outputs.hpp"
#include "tools/report/plots.hpp"
#include "tools/report/run_report.hpp"

namespace navcal::tools {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A fresh folder per test under the system temp dir, removed afterwards.
class TempDir {
 public:
  explicit TempDir(const std::string& tag)
      : path_(fs::temp_directory_path() / ("navcal_report_" + tag + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// ---- a real evaluation, through the writer ---------------------------------------------------
// The inputs are made here, independently of the code under test: a 1.5 x 1 m rectangle driven at
// 0.3 m/s, sampled at 50 Hz; the odometry, in its own frame at the start pose, drifts sideways by
// kDriftMmPerM mm per metre travelled. The reports are what the writers make of their evaluation.

constexpr double kDriftMmPerM = 3.0;

struct Drive {
  std::vector<sim::TruthSample> truth;  // exact pose and odometry at each sample
  core::Trajectory camera, odometry;    // the two trajectories navcal evaluate compares
};

Drive RectangleDrive() {
  const std::vector<Eigen::Vector2d> corners = {{0.3, 0.4}, {1.8, 0.4}, {1.8, 1.4}, {0.3, 1.4}, {0.3, 0.4}};
  const core::Pose2 start{0.3, 0.4, 0.0};
  Drive d;
  std::vector<core::TimedPose> camera, odometry;
  double s_m = 0.0, t_s = 0.0;
  for (std::size_t leg = 0; leg + 1 < corners.size(); ++leg) {
    const Eigen::Vector2d a = corners[leg], b = corners[leg + 1];
    const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());
    const int steps = static_cast<int>(std::round((b - a).norm() / 0.006));  // 6 mm per 20 ms sample
    for (int i = leg == 0 ? 0 : 1; i <= steps; ++i) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / steps);
      if (i > 0 || leg > 0) s_m += (b - a).norm() / steps, t_s += 0.02;
      const core::Pose2 exact{p.x(), p.y(), heading};
      // Sideways drift, to the left of the direction of travel, growing with the distance.
      const double drift_m = kDriftMmPerM * 1e-3 * s_m;
      const core::Pose2 drifted{p.x() - drift_m * std::sin(heading), p.y() + drift_m * std::cos(heading), heading};
      const core::Pose2 in_odom = start.Inverse() * drifted;
      sim::TruthSample sample;
      sample.host_time_s = t_s;
      sample.true_pose = exact;
      sample.odometry_pose = in_odom;
      sample.floor_from_odom = start;
      d.truth.push_back(sample);
      camera.push_back({t_s, exact.x_m, exact.y_m, exact.theta_rad});
      odometry.push_back({t_s, in_odom.x_m, in_odom.y_m, in_odom.theta_rad});
    }
  }
  d.camera = core::Trajectory(camera, true);
  d.odometry = core::Trajectory(odometry, true);
  return d;
}

// A floor calibration fitted to a 6 x 3 grid seen by an ideal 3.5 mm/px camera with a slight
// barrel term, and four control points, as the simulated procedure gives them.
struct Calibration {
  core::FloorCalibrationResult fit;
  std::vector<core::ReferencePoint> reference;
  std::vector<sim::PointObservation> control;
};

Eigen::Vector2d PixelOf(const Eigen::Vector2d& floor_m) {
  const Eigen::Vector2d mm = 1000.0 * floor_m;
  const Eigen::Vector2d centred(mm.x() / 3.5 - 320.0, 240.0 - mm.y() / 3.5);
  return Eigen::Vector2d(320.0, 240.0) + centred * (1.0 + 2e-7 * centred.squaredNorm());
}

Calibration GridCalibration() {
  Calibration c;
  int id = 1;
  for (double y : {0.472, 0.890, 1.259})
    for (double x : {0.330, 0.647, 0.964, 1.281, 1.598, 1.915}) {
      // 1 mm tape error, deterministic: the same points every run.
      const Eigen::Vector2d measured(x + 1e-3 * std::sin(7.0 * id), y + 1e-3 * std::cos(5.0 * id));
      c.reference.push_back({std::to_string(id++), PixelOf({x, y}), measured});
    }
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(0.5, 0.6), Eigen::Vector2d(1.1, 1.0), Eigen::Vector2d(1.7, 0.7), Eigen::Vector2d(0.8, 1.2)}) {
    sim::PointObservation o;
    o.id = "C" + std::to_string(c.control.size() + 1);
    o.pixel_in_image = PixelOf(p);
    o.true_in_floor_m = p;
    o.measured_in_floor_m = p + Eigen::Vector2d(0.8e-3, -0.6e-3);
    c.control.push_back(o);
  }
  c.fit = core::CalibrateFloor(c.reference, core::FloorCalibrationConfig{});
  return c;
}

// What `navcal run` writes for this drive and calibration, built by the same functions.
RunReport SimulatedRunReport(const sim::PaperFigures& paper) {
  const Drive drive = RectangleDrive();
  const core::EvaluationConfig config;
  const core::EvaluationResult result = core::EvaluateTrajectories(drive.camera, drive.odometry, config);
  RunReport report = MakeRunReport(result, config);
  report.scenario_name = "synthetic <test> & co";
  report.field = FieldReport{2230.0, 1630.0};
  const Calibration c = GridCalibration();
  CalibrationReport calibration = MakeCalibrationReport(c.fit, c.reference);
  for (auto& row : calibration.orders) {
    for (const auto& f : c.fit.orders)
      if (row.order == f.order) row.control = ControlPointFigures(f, c.control);
  }
  calibration.chosen.control = ControlPointFigures(c.fit.chosen, c.control);
  AddPaperFigures(paper, calibration);
  report.calibration = calibration;
  core::AlignmentConfig known_start;  // noise-free inputs: the exact start is the drift put in
  known_start.method = core::AlignmentMethod::kKnownStart;
  const auto exact = sim::ExactDrift(drive.truth, {}, known_start);
  const DriftReport e = MakeDriftReport(*exact, 0.0);
  report.truth = TruthReport{
      e.rate_mm_per_m, e.max_error_mm, e.final_error_mm, e.heading_rate_deg_per_m, exact->distance_m, 0.0, 0.0,
      std::nullopt,    std::nullopt};
  report.timing = TimingReport{20.0, 0.5, 500};
  return report;
}

sim::PaperFigures PaperTable3() { return {{8.178, 6.958, 18.273, 179.337}}; }

// The calibration CSVs `navcal run` writes beside report.json, in their column format.
void WriteCalibrationCsvs(const fs::path& dir) {
  std::string ref = "id,px,py,x_mm,y_mm,x_true_mm,y_true_mm,pixel_sd_px,residual_x_mm,residual_y_mm,outlier\n";
  int id = 1;
  for (double y : {472.0, 890.0, 1259.0})
    for (double x : {330.0, 647.0, 964.0, 1281.0, 1598.0, 1915.0}) {
      const double px = 20 + x / 3.5, py = 460 - y / 3.5;  // about 3.5 mm per pixel, image y down
      ref += std::to_string(id) + "," + std::to_string(px) + "," + std::to_string(py) + "," + std::to_string(x) + "," +
             std::to_string(y) + "," + std::to_string(x) + "," + std::to_string(y) + ",0.1," +
             std::to_string(0.5 * std::sin(x)) + "," + std::to_string(0.5 * std::cos(y)) + "," + (id == 5 ? "1" : "0") +
             "\n";
      ++id;
    }
  core::WriteFileAtomic((dir / "calibration" / "reference_points.csv").string(), ref);
  core::WriteFileAtomic((dir / "calibration" / "control_points.csv").string(),
                        "id,px,py,x_mm,y_mm,x_true_mm,y_true_mm,pixel_sd_px,error_x_mm,error_y_mm\n"
                        "1,200,300,630,560,631,561,0.1,1.0,-0.5\n"
                        "2,400,150,1330,1085,1329,1086,0.1,-0.7,0.9\n");
}

// What `navcal run` writes for the rectangle drive: report.json and errors.csv by the writer, and
// the calibration CSVs; returns the report.
RunReport WriteRun(const fs::path& dir, const sim::PaperFigures& paper) {
  const Drive drive = RectangleDrive();
  const core::EvaluationConfig config;
  const core::EvaluationResult result = core::EvaluateTrajectories(drive.camera, drive.odometry, config);
  const RunReport report = SimulatedRunReport(paper);
  WriteEvaluationOutputs(dir.string(), report, result);
  WriteCalibrationCsvs(dir);
  return report;
}

// The src of every <img src="plots/...svg"> (plain scanning: std::regex trips GCC 12 warnings under ASan).
std::set<std::string> ImgSources(const std::string& html) {
  std::set<std::string> out;
  const std::string open = "<img src=\"";
  for (std::size_t at = html.find(open); at != std::string::npos; at = html.find(open, at + 1)) {
    const std::size_t start = at + open.size();
    const std::size_t end = html.find('"', start);
    const std::string src = html.substr(start, end - start);
    if (src.rfind("plots/", 0) == 0 && src.size() > 10 && src.substr(src.size() - 4) == ".svg") out.insert(src);
  }
  return out;
}

TEST(ReportHtmlTest, FullDirectoryGivesPageWithTableAndPlots) {
  TempDir dir("full");
  const RunReport report = WriteRun(dir.path(), PaperTable3());
  WriteReportHtml(dir.path().string(), report);

  const fs::path page = dir.path() / "report.html";
  ASSERT_TRUE(fs::exists(page));
  const std::string html = ReadAll(page);
  // Table 3: the paper's four figures (the scenario declares them) beside ours; an order the
  // three rows of points cannot support shown as a dash with its note.
  for (const char* text : {"8.178", "6.958", "18.273", "179.337", "paper: validation RMS", "—"})
    EXPECT_NE(html.find(text), std::string::npos) << text;
  EXPECT_NE(html.find("class=\"table3\""), std::string::npos);
  ASSERT_TRUE(report.calibration && report.calibration->orders.size() >= 4);
  const auto& order4 = report.calibration->orders[3];
  ASSERT_TRUE(order4.note) << "order 4 from 3 rows of points is not determined";
  EXPECT_NE(html.find(HtmlEscape(*order4.note)), std::string::npos);
  // All text escaped: the scenario name's markup never reaches the page raw.
  EXPECT_EQ(html.find("<test>"), std::string::npos);
  EXPECT_NE(html.find("synthetic &lt;test&gt; &amp; co"), std::string::npos);
  // Drift beside the exact figures, as the writer computed them.
  const auto k = report.evaluation.drift.rate_mm_per_m;
  const auto exact = report.truth->drift_rate_mm_per_m;
  ASSERT_TRUE(k && exact);
  EXPECT_NE(html.find(fmt::format("({:+.1f}%)", 100.0 * (*k - *exact) / *exact)), std::string::npos);
  EXPECT_TRUE(html.find("covers the exact rate") != std::string::npos ||
              html.find("misses the exact rate") != std::string::npos);

  const std::set<std::string> images = ImgSources(html);
  EXPECT_GE(images.size(), 5u) << html;
  for (const auto& src : images) {
    const fs::path svg = dir.path() / src;
    ASSERT_TRUE(fs::exists(svg)) << src;
    const std::string text = ReadAll(svg);
    EXPECT_GT(text.size(), 500u) << src;
    EXPECT_NE(text.find("<svg"), std::string::npos) << src;
    EXPECT_NE(text.find("</svg>"), std::string::npos) << src;
    // The script is kept beside the plot so that a user can re-run it.
    fs::path gp = svg;
    gp.replace_extension(".gp");
    EXPECT_TRUE(fs::exists(gp)) << gp;
  }
  // The six plots of this directory (the reference heading makes the heading errors real).
  for (const char* name :
       {"trajectories", "error_vs_distance", "heading_error", "calibration_residuals", "rms_by_order", "segments"})
    EXPECT_EQ(images.count(std::string("plots/") + name + ".svg"), 1u) << name;
  // No temporary files left behind.
  for (const auto& e : fs::recursive_directory_iterator(dir.path()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(ReportHtmlTest, WithoutDeclaredPaperFiguresThereIsNoPaperColumn) {
  TempDir dir("no_paper");
  const RunReport report = WriteRun(dir.path(), sim::PaperFigures{});
  WriteReportHtml(dir.path().string(), report);
  const std::string html = ReadAll(dir.path() / "report.html");
  for (const char* text : {"8.178", "6.958", "paper: validation RMS", "the paper's best"})
    EXPECT_EQ(html.find(text), std::string::npos) << text;
  EXPECT_EQ(ReadAll(dir.path() / "report.json").find("paper_control_rms_mm"), std::string::npos);
}

TEST(ReportHtmlTest, ExactDriftIsTheDriftAddedToTheInputs) {
  // Known-start alignment of noise-free odometry: the exact slope is the drift put into the
  // inputs, less what the 10 mm path chords cut off the three corners (< 10 mm of 5 m: 0.2%).
  const RunReport report = SimulatedRunReport(sim::PaperFigures{});
  ASSERT_TRUE(report.truth->drift_rate_mm_per_m);
  EXPECT_NEAR(*report.truth->drift_rate_mm_per_m, kDriftMmPerM, 0.01);
}

TEST(ReportHtmlTest, OnlyThePaperScenarioDeclaresThePaperFigures) {
  const std::string scenarios = std::string(NAVCAL_SOURCE_DIR) + "/scenarios/";
  EXPECT_EQ(sim::LoadScenario(scenarios + "paper_2017.yaml").paper.control_rms_mm, PaperTable3().control_rms_mm);
  EXPECT_TRUE(sim::LoadScenario(scenarios + "quick.yaml").paper.control_rms_mm.empty());
}

TEST(ReportJsonTest, HasTheDesignKeys) {
  // docs/design.md's report.json keys are a contract: renaming a field of the report structs breaks this.
  const nlohmann::json j = SimulatedRunReport(PaperTable3());
  const auto has = [&j](const std::string& pointer) {
    EXPECT_TRUE(j.contains(nlohmann::json::json_pointer(pointer))) << pointer;
  };
  for (const char* key : {"chosen_order", "chosen", "orders", "points", "outliers", "radial", "chosen_model"})
    has(std::string("/calibration/") + key);
  for (const char* key : {"order", "n_coeffs", "fit_rms_mm", "loo_rms_mm", "condition_number", "control_rms_mm",
                          "control_rms_truth_mm", "paper_control_rms_mm"})
    has(std::string("/calibration/orders/0/") + key);
  for (const char* key : {"model", "order", "control_rms_mm", "control_rms_truth_mm"})
    has(std::string("/calibration/chosen/") + key);
  for (const char* key : {"id", "px", "py", "x_mm", "y_mm", "residual_mm", "loo_residual_mm", "outlier"})
    has(std::string("/calibration/points/0/") + key);
  for (const char* key : {"distance_m", "rate_mm_per_m", "rate_ci95_mm_per_m", "max_error_mm", "final_error_mm",
                          "heading_rate_deg_per_m", "time_offset_s"})
    has(std::string("/drift/") + key);
  for (const char* key : {"drift_rate_mm_per_m", "time_offset_s"}) has(std::string("/truth/") + key);
  for (const char* key : {"simulated_s", "wall_s", "frames"}) has(std::string("/timing/") + key);
  for (const char* key :
       {"/sync/time_offset_s", "/alignment/method", "/segments/0/translation_pct", "/reanchor/0/threshold_mm",
        "/odometry_calibration/drift_before_mm_per_m", "/gyro/allan", "/samples/paired", "/heading_source"})
    has(key);
}

TEST(ReportJsonTest, RoundTripIsIdentical) {
  RunReport report = SimulatedRunReport(PaperTable3());
  report.inputs = {{"truth", "a.tum"}, {"estimate", "b.tum"}};
  report.other["live"] = {{"stopped_by", "signal"}, {"frames", 12}};  // a key of another writer survives
  const nlohmann::json first = report;
  const nlohmann::json second = first.get<RunReport>();
  EXPECT_EQ(first.dump(2), second.dump(2));
  // And the calibration report alone (`navcal calibrate --json`).
  const nlohmann::json calibration = *report.calibration;
  EXPECT_EQ(nlohmann::json(calibration.get<CalibrationReport>()).dump(), calibration.dump());
}

TEST(ReportHtmlTest, GroupPageHasARowPerRobotAndOnePlotOfEveryRobot) {
  // A group's page: the writer's own per-robot folders (robots/robot_ID/errors.csv) feed one plot
  // of every robot's camera track, and each robot's row links to its own page.
  TempDir dir("group");
  const Drive drive = RectangleDrive();
  const core::EvaluationConfig config;
  const core::EvaluationResult result = core::EvaluateTrajectories(drive.camera, drive.odometry, config);
  RunReport report = SimulatedRunReport(PaperTable3());
  std::vector<RobotReport> robots;
  for (const int id : {7, 12}) {
    const RunReport own = WriteRun(dir.path() / ("robots/robot_" + std::to_string(id)), sim::PaperFigures{});
    AssociationReport association;
    association.method = "motion";
    association.confidence = id == 7 ? 0.999 : 0.42;
    association.track_ids = {id == 7 ? 1 : 2, 5};
    robots.push_back(MakeRobotReport(id, own.evaluation, association));
    robots.back().truth = RobotTruthReport{2.5, 10.0, 0.1, 1.25, 100.0, 5.0};
  }
  report.robots = robots;
  WriteEvaluationOutputs(dir.path().string(), report, result);
  WriteCalibrationCsvs(dir.path());
  WriteReportHtml(dir.path().string(), report);
  const std::string html = ReadAll(dir.path() / "report.html");
  EXPECT_NE(html.find("id=\"robots\""), std::string::npos);
  for (const char* text : {"robots/robot_7/report.html", "robots/robot_12/report.html", "0.999", "0.420", "1, 5"})
    EXPECT_NE(html.find(text), std::string::npos) << text;
  EXPECT_EQ(ImgSources(html).count("plots/robots.svg"), 1u);
  const std::string svg = ReadAll(dir.path() / "plots/robots.svg");
  EXPECT_NE(svg.find("robot 7"), std::string::npos);
  EXPECT_NE(svg.find("robot 12"), std::string::npos);
  // report.json keeps every robot's keys (issue 15's contract) and reads back the same.
  const nlohmann::json j = report;
  for (const char* key :
       {"/robots/1/robot_id", "/robots/1/track_id", "/robots/1/association/method", "/robots/1/association/confidence",
        "/robots/1/drift/rate_mm_per_m", "/robots/1/truth/drift_rate_mm_per_m", "/robots/1/truth/max_error_mm",
        "/robots/1/truth/camera_rms_mm", "/robots/1/odometry_calibration/e_d"})
    EXPECT_TRUE(j.contains(nlohmann::json::json_pointer(key))) << key;
  EXPECT_EQ(nlohmann::json(j.get<RunReport>()).dump(), j.dump());
}

TEST(ReportHtmlTest, ASingleRobotPageHasNoRobotsSection) {
  TempDir dir("single");
  RunReport report = WriteRun(dir.path(), PaperTable3());
  report.robots = std::vector<RobotReport>{
      MakeRobotReport(1, report.evaluation, AssociationReport{"single", std::nullopt, {}, std::nullopt})};
  WriteReportHtml(dir.path().string(), report);
  EXPECT_EQ(ReadAll(dir.path() / "report.html").find("id=\"robots\""), std::string::npos);
}

TEST(ReportHtmlTest, OnlyJsonGivesPageWithSkippedPlotNotes) {
  TempDir dir("json_only");
  const RunReport report = WriteRun(dir.path(), PaperTable3());
  fs::remove(dir.path() / "errors.csv");
  fs::remove_all(dir.path() / "calibration");
  // The page of report.json as read back (what the live loop hands over).
  std::ifstream in(dir.path() / "report.json");
  WriteReportHtml(dir.path().string(), nlohmann::json::parse(in));
  const std::string html = ReadAll(dir.path() / "report.html");
  ASSERT_FALSE(html.empty());
  EXPECT_NE(html.find("plot skipped: errors.csv not found"), std::string::npos);
  EXPECT_NE(html.find("reference_points.csv not found"), std::string::npos);
  // The JSON-only plots are still made; the CSV ones are not referenced.
  const std::set<std::string> images = ImgSources(html);
  EXPECT_EQ(images.count("plots/rms_by_order.svg"), 1u);
  EXPECT_EQ(images.count("plots/segments.svg"), 1u);
  EXPECT_EQ(images.count("plots/trajectories.svg"), 0u);
  EXPECT_FALSE(fs::exists(dir.path() / "plots" / "trajectories.svg"));
}

TEST(ReportHtmlTest, EmptyJsonStillGivesPage) {
  TempDir dir("empty");
  WriteReportHtml(dir.path().string(), nlohmann::json::object());
  const std::string html = ReadAll(dir.path() / "report.html");
  EXPECT_NE(html.find("</html>"), std::string::npos);
  EXPECT_TRUE(ImgSources(html).empty());
  EXPECT_NE(html.find("report.json has no calibration"), std::string::npos);
}

TEST(ReportHtmlTest, MissingGnuplotThrowsClearErrorButWritesPage) {
  TempDir dir("no_gnuplot");
  const RunReport report = WriteRun(dir.path(), PaperTable3());
  ReportHtmlConfig config;
  config.gnuplot.executable = "navcal-no-such-gnuplot";
  try {
    WriteReportHtml(dir.path().string(), report, config);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot not found"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(dir.path() / "report.html"));
  EXPECT_TRUE(ImgSources(ReadAll(dir.path() / "report.html")).empty());
}

TEST(PlotsTest, GnuplotErrorIsReportedAndLeavesNoSvg) {
  TempDir dir("bad_script");
  try {
    RunGnuplot(dir.path().string(), "bad", {}, "plot $nosuchblock using 1:2\n");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.gp"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.path() / "bad.svg"));
  EXPECT_TRUE(fs::exists(dir.path() / "bad.gp"));
}

TEST(PlotsTest, ScriptIsSelfContainedAndWritesBesideItself) {
  TempDir dir("script");
  const fs::path cwd_before = fs::current_path();
  const std::string svg = RunGnuplot(dir.path().string(), "line", {{"xy", {{0, 0}, {1, 2}, {2, NAN}, {3, 1}}}},
                                     "plot $xy using 1:2 with lines title " + GnuplotQuote("it's") + "\n");
  EXPECT_EQ(fs::current_path(), cwd_before);  // gnuplot ran in the output folder, we did not move
  EXPECT_EQ(fs::path(svg), dir.path() / "line.svg");
  const std::string script = ReadAll(dir.path() / "line.gp");
  EXPECT_NE(script.find("set terminal svg size 800,600 dynamic enhanced font 'sans,12'"), std::string::npos);
  EXPECT_NE(script.find("set output 'line.svg'"), std::string::npos);
  EXPECT_NE(script.find("$xy << EOD"), std::string::npos);
  EXPECT_NE(script.find("'it''s'"), std::string::npos);
  EXPECT_FALSE(fs::exists(cwd_before / "line.svg"));
}

TEST(PlotsTest, ResidualPlotHasImageYAxisDownward) {
  TempDir dir("residuals");
  ResidualPlot plot;
  plot.reference = {{100, 50, 10, 0, false}, {500, 400, 0, 40, true}};
  plot.mm_per_40_px = 2.0;
  PlotCalibrationResiduals(dir.path().string(), "res", plot);
  const std::string script = ReadAll(dir.path() / "res.gp");
  // The y range runs from the largest pixel row (bottom) to the smallest (top): image y down.
  const std::size_t at = script.find("set yrange [");
  ASSERT_NE(at, std::string::npos) << script;
  const std::size_t colon = script.find(':', at);
  const double first = std::stod(script.substr(at + 12, colon - at - 12));
  const double second = std::stod(script.substr(colon + 1));
  EXPECT_GT(first, second) << script.substr(at, 40);
  EXPECT_NE(script.find("$outliers << EOD"), std::string::npos);  // outliers drawn as their own series
}

TEST(ReportHtmlTest, HtmlEscapeCoversSpecialCharacters) {
  EXPECT_EQ(HtmlEscape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
}

}  // namespace
}  // namespace navcal::tools
