#include "tools/report/report_html.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "core/base/atomic_file.hpp"
#include "tools/report/plots.hpp"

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

nlohmann::json SyntheticReport() {
  nlohmann::json j;
  j["scenario"] = {
      {"name", "synthetic <test> & co"}, {"seed", 7}, {"robot", {{"track_m", 0.16}, {"wheels", {0.03, 0.03}}}}};
  j["field"] = {{"width_mm", 2230.0}, {"height_mm", 1630.0}};
  nlohmann::json orders = nlohmann::json::array();
  orders.push_back({{"model", "poly"},
                    {"order", 1},
                    {"fit_rms_mm", 7.5},
                    {"loo_rms_mm", 8.1},
                    {"control_rms_mm", 8.0},
                    {"control_rms_truth_mm", 7.2},
                    {"condition_number", 12.5},
                    {"rank", 3},
                    {"note", nullptr}});
  orders.push_back({{"model", "poly"},
                    {"order", 2},
                    {"fit_rms_mm", 2.1},
                    {"loo_rms_mm", 2.9},
                    {"control_rms_mm", 3.0},
                    {"control_rms_truth_mm", 1.9},
                    {"condition_number", 340.0},
                    {"rank", 6},
                    {"note", nullptr}});
  orders.push_back({{"model", "poly"},
                    {"order", 3},
                    {"fit_rms_mm", 1.5},
                    {"loo_rms_mm", nullptr},
                    {"control_rms_mm", nullptr},
                    {"control_rms_truth_mm", nullptr},
                    {"condition_number", 1e9},
                    {"rank", 9},
                    {"note", "rank 9 of 10: three rows cannot fix y^3"}});
  orders.push_back({{"model", "poly"},
                    {"order", 4},
                    {"fit_rms_mm", nullptr},
                    {"loo_rms_mm", nullptr},
                    {"control_rms_mm", nullptr},
                    {"control_rms_truth_mm", nullptr},
                    {"condition_number", nullptr},
                    {"rank", 11},
                    {"note", "rank 11 of 15"}});
  orders.push_back({{"model", "radial"},
                    {"order", nullptr},
                    {"fit_rms_mm", 1.1},
                    {"loo_rms_mm", 1.3},
                    {"control_rms_mm", 2.2},
                    {"control_rms_truth_mm", 1.2},
                    {"condition_number", 50.0},
                    {"rank", 8},
                    {"note", nullptr}});
  j["calibration"] = {{"orders", orders}, {"chosen", orders[4]}, {"chosen_order", nullptr}};
  j["drift"] = {{"distance_m", 2.0},      {"rate_mm_per_m", 3.0},  {"rate_ci95_mm_per_m", {2.7, 3.3}},
                {"max_error_mm", 6.5},    {"final_error_mm", 6.0}, {"heading_rate_deg_per_m", 0.4},
                {"time_offset_s", 0.021}, {"note", nullptr}};
  j["truth"] = {{"drift_rate_mm_per_m", 3.1}, {"time_offset_s", 0.02}, {"max_error_mm", 6.6}};
  j["sync"] = {{"clock", {{"offset_s", 12.5}, {"skew_ppm", 40.0}, {"median_delay_ms", 3.2}}},
               {"latency_s", 0.021},
               {"latency_signal", "angular rate"}};
  j["segments"] = nlohmann::json::array(
      {{{"length_m", 0.5}, {"count", 12}, {"translation_pct", 0.4}, {"rotation_deg_per_m", 0.3}},
       {{"length_m", 1.0}, {"count", 8}, {"translation_pct", 0.35}, {"rotation_deg_per_m", 0.25}},
       {{"length_m", 5.0}, {"count", 0}, {"translation_pct", nullptr}, {"rotation_deg_per_m", nullptr}}});
  j["reanchor"] = nlohmann::json::array(
      {{{"threshold_mm", 10.0}, {"distance_m", nullptr}, {"time_s", nullptr}, {"note", "not reached within 2 m"}}});
  j["odometry_calibration"] = {{"drift_before_mm_per_m", 3.0}, {"drift_after_mm_per_m", 0.8}, {"e_d", 1.002}};
  j["gyro"] = {{"bias_deg_s", 0.01}};
  j["telemetry"] = {{"lines", 500}, {"bad_lines", 2}};
  j["timing"] = {{"simulated_s", 20.0}, {"wall_s", 0.5}, {"frames", 500}};
  return j;
}

void WriteSyntheticCsvs(const fs::path& dir) {
  // A 2 m straight run with the odometry drifting sideways by 3 mm/m.
  std::string errors = "t_s,s_m,error_mm,heading_error_deg,x_ref_mm,y_ref_mm,x_est_mm,y_est_mm\n";
  for (int i = 0; i <= 20; ++i) {
    const double s = 0.1 * i;
    errors += std::to_string(0.5 * i) + "," + std::to_string(s) + "," + std::to_string(3.0 * s) + "," +
              std::to_string(0.4 * s) + "," + std::to_string(300 + 1000 * s) + ",800," +
              std::to_string(300 + 1000 * s) + "," + std::to_string(800 + 3.0 * s) + "\n";
  }
  core::WriteFileAtomic((dir / "errors.csv").string(), errors);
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
  WriteSyntheticCsvs(dir.path());
  WriteReportHtml(dir.path().string(), SyntheticReport());

  const fs::path page = dir.path() / "report.html";
  ASSERT_TRUE(fs::exists(page));
  const std::string html = ReadAll(page);
  // Table 3: the paper's four figures beside ours, the null orders shown as a dash with the note.
  for (const char* text : {"8.178", "6.958", "18.273", "179.337", "7.500", "rank 9 of 10", "—"})
    EXPECT_NE(html.find(text), std::string::npos) << text;
  EXPECT_NE(html.find("class=\"table3\""), std::string::npos);
  // All text escaped: the scenario name's markup never reaches the page raw.
  EXPECT_EQ(html.find("<test>"), std::string::npos);
  EXPECT_NE(html.find("synthetic &lt;test&gt; &amp; co"), std::string::npos);
  // Drift beside the exact figures.
  EXPECT_NE(html.find("<td>3.1</td>"), std::string::npos);  // the exact rate
  EXPECT_NE(html.find("(-3.2%)"), std::string::npos);       // (3.0 - 3.1) / 3.1
  EXPECT_NE(html.find("covers the exact rate"), std::string::npos);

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
  // The six plots of this synthetic dir (heading errors are non-zero here).
  for (const char* name :
       {"trajectories", "error_vs_distance", "heading_error", "calibration_residuals", "rms_by_order", "segments"})
    EXPECT_EQ(images.count(std::string("plots/") + name + ".svg"), 1u) << name;
  // No temporary files left behind.
  for (const auto& e : fs::recursive_directory_iterator(dir.path()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(ReportHtmlTest, OnlyJsonGivesPageWithSkippedPlotNotes) {
  TempDir dir("json_only");
  nlohmann::json report = SyntheticReport();
  core::WriteFileAtomic((dir.path() / "report.json").string(), report.dump(2));
  WriteReportHtml(dir.path().string(), report);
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
  EXPECT_NE(html.find("report.json has no calibration.orders"), std::string::npos);
}

TEST(ReportHtmlTest, MissingGnuplotThrowsClearErrorButWritesPage) {
  TempDir dir("no_gnuplot");
  WriteSyntheticCsvs(dir.path());
  ReportHtmlConfig config;
  config.gnuplot.executable = "navcal-no-such-gnuplot";
  try {
    WriteReportHtml(dir.path().string(), SyntheticReport(), config);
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
