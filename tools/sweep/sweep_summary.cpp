#include "tools/sweep/sweep_summary.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "core/base/atomic_file.hpp"
#include "tools/report/plots.hpp"
#include "tools/report/report_html.hpp"

namespace navcal::tools {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Values of one metric over a group of jobs.
struct Stats {
  std::vector<double> values;  // finite values of the successful jobs
  int jobs = 0;
  int failed = 0;
  double Mean() const {
    if (values.empty()) return kNaN;
    double s = 0.0;
    for (double v : values) s += v;
    return s / static_cast<double>(values.size());
  }
  double Sd() const {
    if (values.size() < 2) return values.empty() ? kNaN : 0.0;
    const double m = Mean();
    double s = 0.0;
    for (double v : values) s += (v - m) * (v - m);
    return std::sqrt(s / static_cast<double>(values.size() - 1));
  }
  double Min() const { return values.empty() ? kNaN : *std::min_element(values.begin(), values.end()); }
  double Max() const { return values.empty() ? kNaN : *std::max_element(values.begin(), values.end()); }
};

using Key = std::vector<std::size_t>;  // value indices of the grouping axes

// A figure of a job that the summary groups: its name and how it follows from the job's metrics
// (NaN when the job has none).
struct Metric {
  const char* name;
  double (*of)(const SweepJobMetrics& m);
};

const Metric kControlRmsTruth{"control_rms_truth_mm",
                              [](const SweepJobMetrics& m) { return m.control_rms_truth_mm.value_or(kNaN); }};
const Metric kLooRms{"loo_rms_mm", [](const SweepJobMetrics& m) { return m.loo_rms_mm.value_or(kNaN); }};
const Metric kDetectionFailure{
    "detection_failure", [](const SweepJobMetrics& m) { return m.detection_rate ? 1.0 - *m.detection_rate : kNaN; }};
const Metric kFalseMarkers{"false_markers", [](const SweepJobMetrics& m) {
                             return m.false_markers ? static_cast<double>(*m.false_markers) : kNaN;
                           }};
const Metric kFalseMarkersPerFrame{"false_markers_per_frame", [](const SweepJobMetrics& m) {
                                     return m.false_markers && m.frames && *m.frames > 0
                                                ? static_cast<double>(*m.false_markers) / static_cast<double>(*m.frames)
                                                : kNaN;
                                   }};
const Metric kDriftError{"drift_error_mm_per_m",
                         [](const SweepJobMetrics& m) { return m.drift_error_mm_per_m.value_or(kNaN); }};
const Metric kAbsDriftError{"abs_drift_error_mm_per_m", [](const SweepJobMetrics& m) {
                              return m.drift_error_mm_per_m ? std::abs(*m.drift_error_mm_per_m) : kNaN;
                            }};

// Groups the finished jobs by the values of `axes` and collects `metric`.
std::map<Key, Stats> Group(const SweepSpec& spec, const SweepResults& results, const std::vector<std::size_t>& axes,
                           const Metric& metric) {
  std::map<Key, Stats> groups;
  for (std::size_t i = 0; i < results.jobs.size(); ++i) {
    if (!results.jobs[i]) continue;
    const SweepJob job = SweepJobAt(spec, i);
    Key key;
    for (std::size_t a : axes) key.push_back(job.value_index[a]);
    Stats& s = groups[key];
    ++s.jobs;
    const double v = metric.of(results.jobs[i]->metrics);
    if (results.jobs[i]->status != "ok" || !std::isfinite(v)) {
      ++s.failed;
    } else {
      s.values.push_back(v);
    }
  }
  return groups;
}

std::optional<std::size_t> FindAxis(const SweepSpec& spec, const std::string& prefix,
                                    std::optional<std::size_t> not_this = std::nullopt) {
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    if (a != not_this && spec.axes[a].path.starts_with(prefix)) return a;
  }
  return std::nullopt;
}

bool IsTuning(const SweepAxis& axis) {
  return axis.path.starts_with("detector.") || axis.path.starts_with("calibration.");
}

std::string Number(double v, const char* format = "{:.2f}") {
  return std::isfinite(v) ? fmt::format(fmt::runtime(format), v) : std::string("–");
}

std::string MeanSd(const Stats& s, const char* format = "{:.2f}") {
  if (s.values.empty()) return "–";
  return Number(s.Mean(), format) + " ± " + Number(s.Sd(), format);
}

std::string Values(const SweepSpec& spec, const std::vector<std::size_t>& axes, const Key& key) {
  std::string out;
  for (std::size_t k = 0; k < axes.size(); ++k)
    out += (k ? ", " : "") + spec.axes[axes[k]].path + " = " + spec.axes[axes[k]].labels[key[k]];
  return out.empty() ? "(the base scenario)" : out;
}

// One plot: `metric` against the values of axis `x` (categorical), one line per value of axis
// `series`, the mean over the other axes and seeds with bars from the smallest to the largest.
struct MetricPlot {
  std::string name, title, ylabel;
  Metric metric;
  std::size_t x = 0;
  std::optional<std::size_t> series;
  bool log_y = false;
};

std::string DrawPlot(const SweepSpec& spec, const SweepResults& results, const MetricPlot& p, const std::string& dir) {
  std::vector<std::size_t> axes = {p.x};
  if (p.series) axes.push_back(*p.series);
  const auto groups = Group(spec, results, axes, p.metric);
  const SweepAxis& xa = spec.axes[p.x];
  const std::size_t ns = p.series ? spec.axes[*p.series].values.size() : 1;
  std::vector<PlotData> data;
  std::string plot;
  bool any = false;
  for (std::size_t s = 0; s < ns; ++s) {
    PlotData d{"s" + std::to_string(s), {}};
    const double shift =
        ns > 1 ? (static_cast<double>(s) - 0.5 * static_cast<double>(ns - 1)) * 0.25 / static_cast<double>(ns) : 0.0;
    for (std::size_t x = 0; x < xa.values.size(); ++x) {
      Key key = {x};
      if (p.series) key.push_back(s);
      const auto it = groups.find(key);
      if (it == groups.end()) continue;
      const Stats& st = it->second;
      double mean = st.Mean(), lo = st.Min(), hi = st.Max();
      if (p.log_y && !(lo > 0.0)) lo = mean, hi = mean;
      if (p.log_y && !(mean > 0.0)) mean = lo = hi = kNaN;
      any = any || std::isfinite(mean);
      d.rows.push_back({static_cast<double>(x) + shift, mean, lo, hi});
    }
    const std::string title = p.series ? spec.axes[*p.series].path + " = " + spec.axes[*p.series].labels[s] : "";
    plot += (plot.empty() ? "plot " : ", \\\n     ") +
            fmt::format("${} using 1:2:3:4 with yerrorlines lw 2 pt 7 title {} noenhanced", d.name,
                        GnuplotQuote(title.empty() ? p.metric.name : title));
    data.push_back(std::move(d));
  }
  if (!any) return "<p class=\"note\">" + HtmlEscape(p.title) + ": no finished job has this figure.</p>";
  std::string xtics;
  for (std::size_t x = 0; x < xa.labels.size(); ++x)
    xtics += (x ? ", " : "") + GnuplotQuote(xa.labels[x]) + " " + std::to_string(x);
  std::string commands = fmt::format(
      "set title {} noenhanced\nset xlabel {} noenhanced\nset ylabel {} noenhanced\n"
      "set xrange [-0.5:{}]\nset xtics ({})\nset grid\nset key outside right top\n",
      GnuplotQuote(p.title), GnuplotQuote(xa.path), GnuplotQuote(p.ylabel), static_cast<double>(xa.values.size()) - 0.5,
      xtics);
  if (p.log_y) commands += "set logscale y\n";
  commands += plot + "\n";
  try {
    const std::string svg = RunGnuplot((std::filesystem::path(dir) / "plots").string(), p.name, data, commands);
    std::ifstream in(svg, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    const std::size_t start = s.find("<svg");
    return "<figure>" + (start == std::string::npos ? s : s.substr(start)) + "<figcaption>" + HtmlEscape(p.title) +
           ": mean over the other axes and the seeds; bars from the smallest to the largest value. plots/" + p.name +
           ".gp re-creates it.</figcaption></figure>";
  } catch (const std::exception& e) {
    return "<p class=\"note\">" + HtmlEscape(p.title) + ": no plot (" + HtmlEscape(e.what()) + ")</p>";
  }
}

std::string Recommendation(const SweepSpec& spec, const SweepResults& results) {
  std::vector<std::size_t> tuning, other;
  for (std::size_t a = 0; a < spec.axes.size(); ++a) (IsTuning(spec.axes[a]) ? tuning : other).push_back(a);
  if (tuning.empty()) tuning.swap(other);
  std::vector<std::size_t> all = tuning;
  all.insert(all.end(), other.begin(), other.end());
  const Metric& metric = kControlRmsTruth;
  const auto pooled = Group(spec, results, tuning, metric);
  const auto cells = Group(spec, results, all, metric);
  // Seed-to-seed spread of a tuning choice: the median of its standard deviations over the seeds
  // in the cells (values of the other axes) it covers.
  const auto seed_sd = [&](const Key& key) -> double {
    std::vector<double> sds;
    for (const auto& [k, s] : cells) {
      if (std::equal(key.begin(), key.end(), k.begin()) && s.values.size() >= 2) sds.push_back(s.Sd());
    }
    if (sds.empty()) return kNaN;
    std::sort(sds.begin(), sds.end());
    const std::size_t n = sds.size();
    return n % 2 ? sds[n / 2] : 0.5 * (sds[n / 2 - 1] + sds[n / 2]);
  };
  const auto best_of = [](const std::map<Key, Stats>& groups, auto&& accept) {
    const Key* best = nullptr;
    double best_mean = INFINITY;
    for (const auto& [k, s] : groups) {
      if (s.failed > 0 || s.values.empty() || !accept(k)) continue;
      if (s.Mean() < best_mean) best_mean = s.Mean(), best = &k;
    }
    return best;
  };
  // A tuning choice is scored by the median over the other axes' values of its mean error there
  // (a cell where a job did not calibrate counts as infinite): one hopeless condition (glare
  // nothing survives) does not decide, and a choice must work in most conditions.
  const auto median_score = [&](const Key& key) -> double {
    std::vector<double> means;
    for (const auto& [k, s] : cells) {
      if (!std::equal(key.begin(), key.end(), k.begin())) continue;
      means.push_back(s.failed > 0 || s.values.empty() ? INFINITY : s.Mean());
    }
    if (means.empty()) return INFINITY;
    std::sort(means.begin(), means.end());
    const std::size_t n = means.size();
    return n % 2 ? means[n / 2] : 0.5 * (means[n / 2 - 1] + means[n / 2]);
  };
  std::string html = "<h2>Recommendation</h2>\n";
  const Key* best = nullptr;
  double best_score = INFINITY;
  for (const auto& [k, s] : pooled) {
    const double score = median_score(k);
    if (score < best_score) best_score = score, best = &k;
  }
  if (!best) return html + "<p>No setting calibrated in most conditions: see the table.</p>\n";
  const Stats& b = pooled.at(*best);
  html += fmt::format(
      "<p class=\"best\"><b>{}</b>: control error against truth {} mm (median over the other axes' values of the "
      "mean there; seed-to-seed spread {} mm; {} of {} jobs calibrated, range {}–{} mm).</p>\n",
      HtmlEscape(Values(spec, tuning, *best)), Number(best_score), Number(seed_sd(*best)), b.values.size(), b.jobs,
      Number(b.Min()), Number(b.Max()));
  if (!other.empty()) {
    std::string where;
    for (std::size_t a : other) where += (where.empty() ? "" : ", ") + spec.axes[a].path;
    html += "<table><tr><th>" + HtmlEscape(where) +
            "</th><th>best setting there</th><th>its control error, mean ± seed sd (mm)</th><th>the overall "
            "choice there (mm)</th></tr>\n";
    const auto by_other = Group(spec, results, other, metric);
    for (const auto& [ok, os] : by_other) {
      std::map<Key, Stats> here;
      for (const auto& [k, s] : cells) {
        if (std::equal(ok.begin(), ok.end(), k.begin() + static_cast<std::ptrdiff_t>(tuning.size())))
          here[Key(k.begin(), k.begin() + static_cast<std::ptrdiff_t>(tuning.size()))] = s;
      }
      const Key* local = best_of(here, [](const Key&) { return true; });
      const auto overall = here.find(*best);
      html += "<tr><td>" + HtmlEscape(Values(spec, other, ok)) + "</td><td>" +
              (local ? HtmlEscape(Values(spec, tuning, *local)) : std::string("none calibrated in every job")) +
              "</td><td>" + (local ? MeanSd(here.at(*local)) : std::string("–")) + "</td><td>" +
              (overall != here.end() ? MeanSd(overall->second) : std::string("–")) + "</td></tr>\n";
    }
    html += "</table>\n";
  }
  return html;
}

std::string Table(const SweepSpec& spec, const SweepResults& results) {
  std::vector<std::size_t> all;
  for (std::size_t a = 0; a < spec.axes.size(); ++a) all.push_back(a);
  const bool drift = spec.metrics == SweepMetrics::kDrift;
  const auto control = Group(spec, results, all, kControlRmsTruth);
  const auto loo = Group(spec, results, all, kLooRms);
  const auto failure = Group(spec, results, all, kDetectionFailure);
  const auto false_markers = Group(spec, results, all, kFalseMarkers);
  const auto drift_error = Group(spec, results, all, kDriftError);
  std::string html = "<h2>Every combination</h2>\n<table><tr>";
  for (const SweepAxis& axis : spec.axes) html += "<th>" + HtmlEscape(axis.path) + "</th>";
  html +=
      "<th>jobs</th><th>not calibrated</th><th>control RMS vs truth (mm)</th><th>LOO RMS (mm)</th>"
      "<th>detection failure (%)</th><th>false markers per job</th>";
  if (drift) html += "<th>drift error (mm/m)</th>";
  html += "</tr>\n";
  for (const auto& [key, s] : failure) {
    html += "<tr>";
    for (std::size_t a = 0; a < key.size(); ++a) html += "<td>" + HtmlEscape(spec.axes[a].labels[key[a]]) + "</td>";
    const auto pct = [](const Stats& st) {
      Stats p = st;
      for (double& v : p.values) v *= 100.0;
      return MeanSd(p, "{:.1f}");
    };
    html += fmt::format("<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>", s.jobs,
                        control.at(key).failed, MeanSd(control.at(key)), MeanSd(loo.at(key)), pct(s),
                        MeanSd(false_markers.at(key), "{:.1f}"));
    if (drift) html += "<td>" + MeanSd(drift_error.at(key), "{:.3f}") + "</td>";
    html += "</tr>\n";
  }
  return html + "</table>\n";
}

}  // namespace

void WriteSweepSummary(const SweepSpec& spec, const SweepResults& results, const std::string& out_dir) {
  std::size_t finished = 0;
  double wall_s = 0.0;
  for (const auto& j : results.jobs) {
    if (!j) continue;
    ++finished;
    wall_s += j->timing.wall_s;
  }
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>navcal sweep " + HtmlEscape(spec.name) +
      "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}"
      "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}"
      "th{background:#f0f0f0}figure{margin:1em 0}figure svg{max-width:100%;height:auto}.note{color:#a33}"
      ".best{font-size:1.1em;background:#eef6ee;padding:.5em}</style></head><body>\n";
  html += "<h1>Sweep " + HtmlEscape(spec.name) + "</h1>\n";
  html += fmt::format(
      "<p>Base scenario {}; {} jobs ({} combinations × {} seeds), sweep seed {}, {} metrics. {} finished{}; "
      "{:.0f} s of job time in all.</p>\n",
      HtmlEscape(spec.base_file), spec.JobCount(), spec.Combinations(), spec.seeds, spec.seed,
      spec.metrics == SweepMetrics::kDrift ? "drift" : "calibration", finished,
      results.missing_ids.empty() ? "" : fmt::format(", {} missing", results.missing_ids.size()), wall_s);
  if (!spec.axes.empty()) {
    html += Recommendation(spec, results);
    html += "<h2>Plots</h2>\n";
    const auto order = FindAxis(spec, "calibration.order");
    const std::size_t x1 = order.value_or(0);
    auto s1 = FindAxis(spec, "camera.", x1);
    if (!s1 && spec.axes.size() > 1) s1 = x1 == 0 ? 1 : 0;
    html += DrawPlot(
        spec, results,
        {"control_error", "Control error against truth", "control RMS vs truth (mm)", kControlRmsTruth, x1, s1, true},
        out_dir);
    const std::size_t x2 = FindAxis(spec, "detector.threshold").value_or(0);
    auto s2 = FindAxis(spec, "scene.glare_level", x2);
    if (!s2 && spec.axes.size() > 1) s2 = x2 == 0 ? 1 : 0;
    html += DrawPlot(spec, results,
                     {"detection_failure", "Detection failure rate (frames without the LED)",
                      "share of frames without the LED", kDetectionFailure, x2, s2, false},
                     out_dir);
    html += DrawPlot(spec, results,
                     {"false_markers", "False markers per frame (glare detected as markers)", "false markers per frame",
                      kFalseMarkersPerFrame, x2, s2, false},
                     out_dir);
    if (spec.metrics == SweepMetrics::kDrift) {
      html += DrawPlot(spec, results,
                       {"drift_error", "Drift rate error: camera against exact", "|camera - exact| (mm/m)",
                        kAbsDriftError, x1, s1, false},
                       out_dir);
    }
    html += Table(spec, results);
  }
  if (!results.missing_ids.empty()) {
    html += "<h2>Missing jobs</h2>\n<p>";
    for (std::size_t i = 0; i < results.missing_ids.size(); ++i) html += (i ? " " : "") + results.missing_ids[i];
    html += "</p>\n";
  }
  html += "<p>Per-job results: results.csv and jobs/*.json.</p>\n</body></html>\n";
  core::WriteFileAtomic((std::filesystem::path(out_dir) / "summary.html").string(), html);
}

}  // namespace navcal::tools
