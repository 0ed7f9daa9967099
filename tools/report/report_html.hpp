#pragma once

#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "tools/report/plots.hpp"
#include "tools/report/run_report.hpp"

namespace navcal::tools {

/// How the HTML report is made.
struct ReportHtmlConfig {
  GnuplotConfig gnuplot;               ///< the plotting program
  std::size_t max_plot_points = 4000;  ///< longer CSV series are thinned (every n-th row, last kept) for the SVGs
};

/// Writes DIR/report.html: a self-contained page (inline CSS) of `report` (what report.json of
/// `navcal run` / `navcal evaluate` holds) with the plots DIR/plots/NAME.svg (and NAME.gp, the gnuplot
/// script that re-creates each) made from DIR/errors.csv, DIR/calibration/reference_points.csv,
/// DIR/calibration/control_points.csv and the JSON. A missing or unreadable CSV (or JSON section)
/// skips its plot with a note on the page; the paper's column appears only when the report's
/// calibration rows carry `paper_control_rms_mm`. The page is written atomically. If gnuplot is missing
/// or fails, the page is still written (with the failure noted where the plot would be) and then a
/// std::runtime_error naming the problem is thrown.
void WriteReportHtml(const std::string& dir, const RunReport& report);

/// The same with a chosen gnuplot and plot size limit.
void WriteReportHtml(const std::string& dir, const RunReport& report, const ReportHtmlConfig& config);

/// The same for a report already turned into JSON (the live loop, until it builds a RunReport):
/// read back into a RunReport first.
void WriteReportHtml(const std::string& dir, const nlohmann::json& report);

/// `text` escaped for HTML element content and attribute values (& < > " ').
std::string HtmlEscape(const std::string& text);

}  // namespace navcal::tools
