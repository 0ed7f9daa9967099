#include "tools/report/report_html.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Dense>

#include "core/base/atomic_file.hpp"
#include "core/base/csv.hpp"
#include "core/base/error.hpp"

namespace navcal::tools {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr const char* kDash = "—";

// ---- formatting ----------------------------------------------------------------------------

// Three decimals for everyday magnitudes (mm figures compare with the paper's 8.178), trailing
// zeros dropped; four significant digits for small or large ones (time offsets, condition numbers).
std::string FormatDouble(double v) {
  if (!std::isfinite(v)) return kDash;
  const double a = std::fabs(v);
  if (a == 0.0) return "0";
  if (a < 1.0 || a >= 1e5) return fmt::format("{:.4g}", v);
  std::string text = fmt::format("{:.3f}", v);
  while (text.back() == '0') text.pop_back();
  if (text.back() == '.') text.pop_back();
  return text;
}

// Table 3 cells: always three decimals, as the paper prints them.
std::string FormatFixed3(double v) { return std::isfinite(v) ? fmt::format("{:.3f}", v) : std::string(kDash); }

std::string FormatScalar(const Json& v) {
  if (v.is_null()) return std::string("<span class=\"null\">") + kDash + "</span>";
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number_unsigned()) return std::to_string(v.get<unsigned long long>());
  if (v.is_number()) return FormatDouble(v.get<double>());
  if (v.is_string()) return HtmlEscape(v.get<std::string>());
  return HtmlEscape(v.dump());
}

bool IsScalar(const Json& v) { return !v.is_object() && !v.is_array(); }

std::string RenderValue(const Json& v, bool collapsible, int depth);

// A list of objects as one table with the union of their keys as columns (`first` in that
// order, then the others as they come).
std::string RenderObjectList(const Json& list, bool collapsible, int depth,
                             const std::vector<std::string>& first = {}) {
  std::vector<std::string> columns;
  for (const auto& k : first)
    if (std::any_of(list.begin(), list.end(), [&](const Json& item) { return item.contains(k); })) columns.push_back(k);
  for (const auto& item : list)
    for (const auto& [k, unused] : item.items())
      if (std::find(columns.begin(), columns.end(), k) == columns.end()) columns.push_back(k);
  std::string out = "<table class=\"list\"><tr>";
  for (const auto& c : columns) out += "<th>" + HtmlEscape(c) + "</th>";
  out += "</tr>\n";
  for (const auto& item : list) {
    out += "<tr>";
    for (const auto& c : columns) {
      const auto it = item.find(c);
      out += "<td>" + (it == item.end() ? std::string() : RenderValue(*it, collapsible, depth + 1)) + "</td>";
    }
    out += "</tr>\n";
  }
  return out + "</table>";
}

std::string RenderValue(const Json& v, bool collapsible, int depth) {
  if (IsScalar(v)) return FormatScalar(v);
  if (v.empty()) return v.is_array() ? "[]" : "{}";
  if (v.is_array()) {
    if (std::all_of(v.begin(), v.end(), IsScalar)) {
      std::string out = "[";
      std::size_t i = 0;
      for (const auto& e : v) {
        if (i == 50) {
          out += fmt::format(", … ({} more)", v.size() - 50);
          break;
        }
        out += (i++ ? ", " : "") + FormatScalar(e);
      }
      return out + "]";
    }
    if (std::all_of(v.begin(), v.end(), [](const Json& e) { return e.is_object(); }))
      return RenderObjectList(v, collapsible, depth);
  }
  std::string table = "<table class=\"kv\">\n";
  std::size_t index = 0;
  for (const auto& [k, child] : v.items()) {
    const std::string key = v.is_array() ? fmt::format("[{}]", index++) : k;
    std::string cell = RenderValue(child, collapsible, depth + 1);
    const bool scalar_list = child.is_array() && std::all_of(child.begin(), child.end(), IsScalar);
    if (collapsible && !IsScalar(child) && !child.empty() && !scalar_list)
      cell = fmt::format("<details{}><summary>{} {}</summary>{}</details>", depth < 1 ? " open" : "", child.size(),
                         child.is_array() ? "items" : "entries", cell);
    table += "<tr><th>" + HtmlEscape(key) + "</th><td>" + cell + "</td></tr>\n";
  }
  return table + "</table>";
}

// A key/value table of an object's members, the `first` keys in that order, the rest after.
std::string KeyValueTable(const Json& obj, const std::vector<std::string>& first = {},
                          const std::vector<std::string>& skip = {}) {
  if (!obj.is_object()) return "<p>" + RenderValue(obj, false, 0) + "</p>";
  std::string out = "<table class=\"kv\">\n";
  const auto row = [&](const std::string& k, const Json& v) {
    out += "<tr><th>" + HtmlEscape(k) + "</th><td>" + RenderValue(v, false, 1) + "</td></tr>\n";
  };
  for (const auto& k : first)
    if (const auto it = obj.find(k); it != obj.end()) row(k, *it);
  for (const auto& [k, v] : obj.items())
    if (std::find(first.begin(), first.end(), k) == first.end() && std::find(skip.begin(), skip.end(), k) == skip.end())
      row(k, v);
  return out + "</table>\n";
}

std::string Note(const std::string& text) { return "<p class=\"note\">" + HtmlEscape(text) + "</p>\n"; }

// A table cell for a figure: "—" with the row's note as tooltip when null.
std::string Cell(const std::optional<double>& v, const std::string& note, bool fixed3 = false) {
  if (!v)
    return "<td class=\"null\" title=\"" + HtmlEscape(note.empty() ? "not available" : note) + "\">" + kDash + "</td>";
  return "<td>" + (fixed3 ? FormatFixed3(*v) : FormatDouble(*v)) + "</td>";
}

// ---- CSV input -----------------------------------------------------------------------------

struct CsvInput {
  std::optional<core::CsvTable> table;
  std::string note;  // why there is no table
};

CsvInput ReadCsv(const fs::path& path, const std::string& shown_name) {
  CsvInput in;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    in.note = shown_name + " not found";
    return in;
  }
  try {
    in.table = core::CsvTable::Read(path.string());
    if (in.table->rows() == 0) {
      in.table.reset();
      in.note = shown_name + " has no rows";
    }
  } catch (const core::InputError& e) {
    in.note = std::string("cannot read ") + shown_name + ": " + e.what();
  }
  return in;
}

// A column as numbers (NaN where empty or not a finite number); empty vector if the column is absent.
std::vector<double> Column(const core::CsvTable& t, const std::string& name) {
  const auto c = t.FindColumn(name);
  if (!c) return {};
  std::vector<double> out(t.rows(), NAN);
  for (std::size_t r = 0; r < t.rows(); ++r)
    if (c && *c < t.Row(r).size())
      if (const auto v = core::ParseFiniteDouble(t.Field(r, *c))) out[r] = *v;
  return out;
}

std::optional<std::string> MissingColumn(const core::CsvTable& t, const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (!t.FindColumn(n)) return n;
  return std::nullopt;
}

bool Truthy(const std::string& s) { return s == "1" || s == "true" || s == "yes" || s == "True" || s == "TRUE"; }

// Indices of rows kept for a plot: every n-th so that at most `max_points` remain, the last kept.
std::vector<std::size_t> Thinned(std::size_t n, std::size_t max_points) {
  std::vector<std::size_t> keep;
  if (n == 0) return keep;
  const std::size_t stride = max_points > 0 && n > max_points ? (n + max_points - 1) / max_points : 1;
  for (std::size_t i = 0; i < n; i += stride) keep.push_back(i);
  if (keep.back() != n - 1) keep.push_back(n - 1);
  return keep;
}

std::vector<PlotPoint> Pairs(const std::vector<double>& x, const std::vector<double>& y,
                             const std::vector<std::size_t>& keep) {
  std::vector<PlotPoint> out;
  for (const std::size_t i : keep)
    if (std::isfinite(x[i]) && std::isfinite(y[i])) out.push_back({x[i], y[i]});
  return out;
}

// ---- plots ---------------------------------------------------------------------------------

// What became of one plot: its figure on the page, or a note why it is missing.
struct Figure {
  std::string name;     // file stem in plots/
  std::string caption;  // what it shows
  std::string note;     // non-empty: skipped or failed, and why
  bool made = false;
};

class PlotMaker {
 public:
  PlotMaker(fs::path plot_dir, const GnuplotConfig& gnuplot) : plot_dir_(std::move(plot_dir)), gnuplot_(gnuplot) {}

  // Runs `draw` for the plot `name`; on failure records the error (thrown after the page is written).
  Figure Make(const std::string& name, const std::string& caption,
              const std::function<void(const std::string&)>& draw) {
    Figure f{name, caption, {}, false};
    try {
      draw(plot_dir_.string());
      f.made = true;
    } catch (const std::exception& e) {
      f.note = std::string("plot failed: ") + e.what();
      if (first_error_.empty()) first_error_ = e.what();
    }
    return f;
  }

  // A plot that cannot be drawn from the data: any old files of that name are removed.
  Figure Skip(const std::string& name, const std::string& caption, const std::string& why) {
    std::error_code ec;
    fs::remove(plot_dir_ / (name + ".svg"), ec);
    fs::remove(plot_dir_ / (name + ".gp"), ec);
    return Figure{name, caption, "plot skipped: " + why, false};
  }

  const std::string& first_error() const { return first_error_; }
  const GnuplotConfig& gnuplot() const { return gnuplot_; }

 private:
  fs::path plot_dir_;
  GnuplotConfig gnuplot_;
  std::string first_error_;
};

std::string FigureHtml(const Figure& f) {
  if (!f.made)
    return "<div class=\"figure missing\"><p><b>" + HtmlEscape(f.caption) + "</b></p>" + Note(f.note) + "</div>\n";
  const std::string svg = "plots/" + f.name + ".svg";
  return "<figure><img src=\"" + HtmlEscape(svg) + "\" alt=\"" + HtmlEscape(f.caption) +
         "\" width=\"800\" height=\"600\"><figcaption>" + HtmlEscape(f.caption) + " <span class=\"files\">(<a href=\"" +
         HtmlEscape(svg) + "\">" + HtmlEscape(f.name) + ".svg</a>, gnuplot script <a href=\"plots/" +
         HtmlEscape(f.name) + ".gp\">" + HtmlEscape(f.name) + ".gp</a>)</span></figcaption></figure>\n";
}

struct ErrorsCsvFigures {
  Figure trajectories, error, heading;
  std::size_t rows = 0, plotted = 0;
};

ErrorsCsvFigures ErrorFigures(PlotMaker& maker, const fs::path& dir, const RunReport& report, std::size_t max_points) {
  ErrorsCsvFigures out;
  const std::string traj_caption = "Trajectories on the floor: camera (blue) against odometry (red)";
  const std::string error_caption =
      "Position error against distance travelled, with the drift line k·s and its 95% band";
  const std::string heading_caption = "Heading error against distance travelled";
  const CsvInput in = ReadCsv(dir / "errors.csv", "errors.csv");
  if (!in.table) {
    out.trajectories = maker.Skip("trajectories", traj_caption, in.note);
    out.error = maker.Skip("error_vs_distance", error_caption, in.note);
    out.heading = maker.Skip("heading_error", heading_caption, in.note);
    return out;
  }
  const core::CsvTable& t = *in.table;
  out.rows = t.rows();
  const auto keep = Thinned(t.rows(), max_points);
  out.plotted = keep.size();

  if (const auto missing = MissingColumn(t, {"x_ref_mm", "y_ref_mm", "x_est_mm", "y_est_mm"})) {
    out.trajectories = maker.Skip("trajectories", traj_caption, "errors.csv has no column " + *missing);
  } else {
    TrajectoryPlot p;
    p.reference_mm = Pairs(Column(t, "x_ref_mm"), Column(t, "y_ref_mm"), keep);
    p.estimate_mm = Pairs(Column(t, "x_est_mm"), Column(t, "y_est_mm"), keep);
    if (report.field && report.field->width_mm > 0 && report.field->height_mm > 0)
      p.field_size_mm = PlotPoint{report.field->width_mm, report.field->height_mm};
    if (report.inputs && report.inputs->contains("truth")) {
      p.reference_label = "truth: " + report.inputs->at("truth");
      p.estimate_label = "estimate: " + (report.inputs->contains("estimate") ? report.inputs->at("estimate") : "");
    } else {
      p.reference_label = "camera (reference)";
      p.estimate_label = "odometry (aligned to the floor)";
    }
    if (p.reference_mm.empty() && p.estimate_mm.empty())
      out.trajectories = maker.Skip("trajectories", traj_caption, "errors.csv has no finite positions");
    else
      out.trajectories = maker.Make("trajectories", traj_caption, [&](const std::string& d) {
        PlotTrajectories(d, "trajectories", p, maker.gnuplot());
      });
  }

  const std::vector<double> s = Column(t, "s_m");
  if (s.empty() || !t.FindColumn("error_mm")) {
    out.error = maker.Skip("error_vs_distance", error_caption, "errors.csv has no columns s_m, error_mm");
  } else {
    ErrorPlot p;
    p.error_mm = Pairs(s, Column(t, "error_mm"), keep);
    const DriftReport& drift = report.evaluation.drift;
    p.rate_mm_per_m = drift.rate_mm_per_m;
    if (const auto& ci = drift.rate_ci95_mm_per_m) {
      p.rate_lo_mm_per_m = (*ci)[0];
      p.rate_hi_mm_per_m = (*ci)[1];
    }
    if (p.error_mm.empty())
      out.error = maker.Skip("error_vs_distance", error_caption, "errors.csv has no finite errors");
    else
      out.error = maker.Make("error_vs_distance", error_caption, [&](const std::string& d) {
        PlotErrorVsDistance(d, "error_vs_distance", p, maker.gnuplot());
      });
  }

  const std::vector<double> heading = Column(t, "heading_error_deg");
  HeadingPlot hp;
  if (!s.empty() && !heading.empty()) hp.error_deg = Pairs(s, heading, keep);
  hp.rate_deg_per_m = report.evaluation.drift.heading_rate_deg_per_m;
  // Without a measured reference heading the evaluation writes zeros and a null heading rate.
  const bool all_zero =
      std::all_of(hp.error_deg.begin(), hp.error_deg.end(), [](const PlotPoint& p) { return p.y == 0; });
  if (hp.error_deg.empty())
    out.heading = maker.Skip("heading_error", heading_caption, "errors.csv has no heading_error_deg values");
  else if (all_zero && !hp.rate_deg_per_m)
    out.heading = maker.Skip("heading_error", heading_caption, "no reference heading (heading error column all zero)");
  else
    out.heading = maker.Make("heading_error", heading_caption,
                             [&](const std::string& d) { PlotHeadingError(d, "heading_error", hp, maker.gnuplot()); });
  return out;
}

struct PointRows {
  std::vector<double> px, py, x, y, dx, dy;
  std::vector<bool> outlier;
};

Figure ResidualFigure(PlotMaker& maker, const fs::path& dir) {
  const std::string caption =
      "Floor calibration residuals over the image: reference points (blue, outliers red) and control points (green)";
  const CsvInput ref = ReadCsv(dir / "calibration" / "reference_points.csv", "calibration/reference_points.csv");
  const CsvInput ctl = ReadCsv(dir / "calibration" / "control_points.csv", "calibration/control_points.csv");
  const auto rows = [](const core::CsvTable& t, const char* dx, const char* dy, std::string* why) {
    PointRows r;
    if (const auto missing = MissingColumn(t, {"px", "py", "x_mm", "y_mm", dx, dy})) {
      *why = t.source() + " has no column " + *missing;
      return r;
    }
    r.px = Column(t, "px"), r.py = Column(t, "py"), r.x = Column(t, "x_mm"), r.y = Column(t, "y_mm");
    r.dx = Column(t, dx), r.dy = Column(t, dy);
    const auto oc = t.FindColumn("outlier");
    for (std::size_t i = 0; i < t.rows(); ++i)
      r.outlier.push_back(oc && *oc < t.Row(i).size() && Truthy(t.Field(i, *oc)));
    return r;
  };
  std::string why_ref = ref.note, why_ctl = ctl.note;
  PointRows r, c;
  if (ref.table) r = rows(*ref.table, "residual_x_mm", "residual_y_mm", &why_ref);
  if (ctl.table) c = rows(*ctl.table, "error_x_mm", "error_y_mm", &why_ctl);
  if (r.px.empty() && c.px.empty()) return maker.Skip("calibration_residuals", caption, why_ref + "; " + why_ctl);

  // Residuals are floor-frame mm; draw each in the image direction it corresponds to, through the
  // linear part J of the affine image_from_floor fit (px = J·p_mm + c) over all points, so that
  // arrows point where the error lies in the picture. Identity when the fit is degenerate.
  std::vector<std::array<double, 4>> pts;
  for (const PointRows* set : {&r, &c})
    for (std::size_t i = 0; i < set->px.size(); ++i)
      if (std::isfinite(set->px[i] + set->py[i] + set->x[i] + set->y[i]))
        pts.push_back({set->x[i], set->y[i], set->px[i], set->py[i]});
  Eigen::Matrix2d jacobian = Eigen::Matrix2d::Identity();
  if (pts.size() >= 3) {
    Eigen::MatrixXd a(pts.size(), 3), b(pts.size(), 2);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      a.row(static_cast<Eigen::Index>(i)) << pts[i][0], pts[i][1], 1.0;
      b.row(static_cast<Eigen::Index>(i)) << pts[i][2], pts[i][3];
    }
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
    if (qr.rank() == 3) {
      const Eigen::MatrixXd m = qr.solve(b);  // 3 x 2
      const Eigen::Matrix2d j = m.topRows(2).transpose();
      if (std::isfinite(j.sum()) && std::fabs(j.determinant()) > 1e-12) jacobian = j;
    }
  }
  ResidualPlot plot;
  double longest_px = 0.0, longest_mm = 0.0;
  const auto arrows = [&](const PointRows& set, std::vector<ResidualArrow>* out) {
    for (std::size_t i = 0; i < set.px.size(); ++i) {
      if (!std::isfinite(set.px[i] + set.py[i] + set.dx[i] + set.dy[i])) continue;
      const Eigen::Vector2d v = jacobian * Eigen::Vector2d(set.dx[i], set.dy[i]);
      if (v.norm() > longest_px) longest_px = v.norm(), longest_mm = std::hypot(set.dx[i], set.dy[i]);
      out->push_back({set.px[i], set.py[i], v.x(), v.y(), set.outlier[i]});
    }
  };
  arrows(r, &plot.reference);
  arrows(c, &plot.control);
  if (plot.reference.empty() && plot.control.empty())
    return maker.Skip("calibration_residuals", caption, "no finite residuals in the calibration CSV files");
  const double scale = longest_px > 0 ? 40.0 / longest_px : 0.0;  // the longest arrow is 40 px
  for (auto* list : {&plot.reference, &plot.control})
    for (auto& a : *list) a.dx_px *= scale, a.dy_px *= scale;
  plot.mm_per_40_px = longest_mm;
  std::string full_caption = caption;
  if (!ctl.table) full_caption += " (" + why_ctl + ")";
  if (!ref.table) full_caption += " (" + why_ref + ")";
  return maker.Make("calibration_residuals", full_caption, [&](const std::string& d) {
    PlotCalibrationResiduals(d, "calibration_residuals", plot, maker.gnuplot());
  });
}

// ---- the calibration rows ------------------------------------------------------------------

std::string ModelName(const ModelFitReport& row) {
  if (row.model == "radial") return "radial";
  if (row.model == "blend") {
    std::string parts;
    for (const auto& [name, weight] : row.blend)
      parts += fmt::format("{}{} {:.2f}", parts.empty() ? "" : ", ", name, weight);
    return "blend (" + parts + ")";
  }
  if (row.order) return fmt::format("polynomial order {}", *row.order);
  return row.model.empty() ? "model" : row.model;
}

// The rows of the calibration table: the polynomial orders as fitted, then the radial model, then
// the blend when one was chosen.
std::vector<const ModelFitReport*> CalibrationRows(const CalibrationReport& c) {
  std::vector<const ModelFitReport*> rows;
  for (const auto& row : c.orders) rows.push_back(&row);
  if (c.radial) rows.push_back(&*c.radial);
  if (c.chosen.model == "blend") rows.push_back(&c.chosen);
  return rows;
}

// True when the scenario declared the paper's figures (report.json has them on its rows).
bool HasPaperFigures(const CalibrationReport& c) {
  return std::any_of(c.orders.begin(), c.orders.end(), [](const ModelFitReport& r) { return r.paper_control_rms_mm; });
}

std::optional<double> ControlRms(const ModelFitReport& row) {
  return row.control ? row.control->control_rms_mm : std::nullopt;
}
std::optional<double> ControlRmsTruth(const ModelFitReport& row) {
  return row.control ? row.control->control_rms_truth_mm : std::nullopt;
}

Figure RmsFigure(PlotMaker& maker, const RunReport& report) {
  const bool paper = report.calibration && HasPaperFigures(*report.calibration);
  const std::string caption =
      std::string("Calibration RMS by polynomial order (log scale)") + (paper ? ", ours and the paper's Table 3" : "");
  if (!report.calibration || report.calibration->orders.empty())
    return maker.Skip("rms_by_order", caption, "report.json has no calibration.orders");
  const CalibrationReport& c = *report.calibration;
  RmsByOrderPlot plot;
  using Getter = std::optional<double> (*)(const ModelFitReport&);
  const std::pair<Getter, const char*> series[] = {
      {[](const ModelFitReport& r) { return r.fit_rms_mm; }, "ours: fit RMS (reference points)"},
      {[](const ModelFitReport& r) { return r.loo_rms_mm; }, "ours: leave-one-out RMS"},
      {&ControlRms, "ours: control points vs measured"},
      {&ControlRmsTruth, "ours: control points vs exact truth"}};
  for (const auto& [get, label] : series) {
    RmsSeries s{label, {}};
    for (const auto& row : c.orders)
      if (const auto v = get(row); v && row.order) s.points.push_back({static_cast<double>(*row.order), *v});
    plot.series.push_back(s);
  }
  plot.paper.label = "paper: validation RMS (Table 3)";
  for (const auto& row : c.orders)
    if (row.order && row.paper_control_rms_mm)
      plot.paper.points.push_back({static_cast<double>(*row.order), *row.paper_control_rms_mm});
  if (const auto v = ControlRmsTruth(c.chosen)) {
    plot.chosen_rms_mm = v;
    plot.chosen_label = fmt::format("chosen ({}): control vs truth {:.3f} mm", ModelName(c.chosen), *v);
  } else if (const auto m = ControlRms(c.chosen)) {
    plot.chosen_rms_mm = m;
    plot.chosen_label = fmt::format("chosen ({}): control vs measured {:.3f} mm", ModelName(c.chosen), *m);
  }
  return maker.Make("rms_by_order", caption,
                    [&](const std::string& d) { PlotRmsByOrder(d, "rms_by_order", plot, maker.gnuplot()); });
}

Figure SegmentFigure(PlotMaker& maker, const RunReport& report) {
  const std::string caption = "Segment errors (KITTI style) against segment length";
  const auto& segments = report.evaluation.segments;
  SegmentPlot plot;
  for (const auto& s : segments) {
    if (s.translation_pct) plot.translation_pct.push_back({s.length_m, *s.translation_pct});
    if (s.rotation_deg_per_m) plot.rotation_deg_per_m.push_back({s.length_m, *s.rotation_deg_per_m});
  }
  if (plot.translation_pct.empty())
    return maker.Skip("segments", caption,
                      segments.empty()
                          ? "report.json has no segments"
                          : "no segment with a translation error (the path is shorter than every segment)");
  return maker.Make("segments", caption,
                    [&](const std::string& d) { PlotSegments(d, "segments", plot, maker.gnuplot()); });
}

// ---- page sections -------------------------------------------------------------------------

constexpr const char* kCss = R"css(
body { font-family: system-ui, sans-serif; margin: 0 auto; max-width: 1150px; padding: 1em 2em; color: #222; }
h1 { border-bottom: 3px solid #1f4fd8; padding-bottom: .2em; }
h2 { border-bottom: 1px solid #ccc; margin-top: 2em; }
nav a { margin-right: 1em; }
table { border-collapse: collapse; margin: .6em 0; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: left; vertical-align: top; }
th { background: #f2f4f8; }
table.list td, table.table3 td { text-align: right; }
table.table3 td.text, table.list td.text { text-align: left; }
td.null, span.null { color: #999; }
tr.chosen td { background: #eef7ee; font-weight: bold; }
.note { color: #8a5a00; font-size: .92em; }
.cards { display: flex; flex-wrap: wrap; gap: .8em; }
.card { border: 1px solid #ccc; border-radius: 6px; padding: .6em 1em; min-width: 13em; background: #fafbfd; }
.card .value { font-size: 1.5em; font-weight: bold; }
.card .detail { color: #555; font-size: .9em; }
figure { margin: 1em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { color: #444; font-size: .95em; }
.files { color: #777; font-size: .9em; }
.figure.missing { border: 1px dashed #c9a; padding: .3em 1em; margin: 1em 0; }
details summary { cursor: pointer; color: #1f4fd8; }
)css";

struct Card {
  std::string label, value, detail;
};

std::string Cards(const std::vector<Card>& cards) {
  std::string out = "<div class=\"cards\">\n";
  for (const auto& c : cards)
    out += "<div class=\"card\"><div class=\"label\">" + HtmlEscape(c.label) + "</div><div class=\"value\">" +
           HtmlEscape(c.value) + "</div><div class=\"detail\">" + HtmlEscape(c.detail) + "</div></div>\n";
  return out + "</div>\n";
}

std::string Fmt(const std::optional<double>& v, const char* unit = "") {
  return v ? FormatDouble(*v) + (unit[0] ? std::string(" ") + unit : std::string()) : std::string(kDash);
}

std::string Summary(const RunReport& report) {
  std::vector<Card> cards;
  if (report.calibration) {
    const CalibrationReport& c = *report.calibration;
    const auto truth = ControlRmsTruth(c.chosen);
    const auto measured = ControlRms(c.chosen);
    std::string detail = truth ? "control RMS vs exact truth" : "control RMS vs measured";
    std::optional<double> paper_best;
    for (const auto& row : c.orders)
      if (row.paper_control_rms_mm && (!paper_best || *row.paper_control_rms_mm < *paper_best))
        paper_best = row.paper_control_rms_mm;
    if (paper_best) detail += "; the paper's best: " + FormatFixed3(*paper_best) + " mm";
    cards.push_back(
        {"chosen calibration: " + ModelName(c.chosen), truth ? Fmt(truth, "mm") : Fmt(measured, "mm"), detail});
  }
  const DriftReport& drift = report.evaluation.drift;
  const auto k = drift.rate_mm_per_m;
  std::string ci;
  if (const auto& c = drift.rate_ci95_mm_per_m) ci = "95% interval [" + Fmt((*c)[0]) + ", " + Fmt((*c)[1]) + "] mm/m";
  cards.push_back({"drift rate (camera-measured)", Fmt(k, "mm/m"), ci});
  if (const auto exact = report.truth ? report.truth->drift_rate_mm_per_m : std::nullopt) {
    const std::string diff =
        k && *exact != 0 ? fmt::format("measured − exact: {:+.1f}%", 100.0 * (*k - *exact) / *exact) : "";
    cards.push_back({"drift rate (exact, from true poses)", Fmt(exact, "mm/m"), diff});
  }
  cards.push_back(
      {"maximum position error", Fmt(drift.max_error_mm, "mm"), "over " + Fmt(drift.distance_m, "m") + " travelled"});
  if (!report.evaluation.reanchor.empty()) {
    const ReanchorReport& a = report.evaluation.reanchor.front();
    cards.push_back({"re-anchor after (" + FormatDouble(a.threshold_mm) + " mm)",
                     a.distance_m ? Fmt(a.distance_m, "m") : std::string("not reached"),
                     a.time_s ? Fmt(a.time_s, "s") : a.note.value_or("")});
  }
  if (report.timing && report.timing->wall_s > 0)
    cards.push_back(
        {"speed", fmt::format("{:.1f}× real time", report.timing->simulated_s / report.timing->wall_s),
         Fmt(report.timing->simulated_s, "s") + " simulated in " + Fmt(report.timing->wall_s, "s") + " wall"});
  if (report.telemetry)
    cards.push_back({"telemetry lines", std::to_string(report.telemetry->lines),
                     std::to_string(report.telemetry->bad_lines) + " bad lines"});
  return Cards(cards);
}

std::string Table3(const RunReport& report) {
  if (!report.calibration) return Note("report.json has no calibration (not a simulated run)");
  const CalibrationReport& c = *report.calibration;
  const bool paper = HasPaperFigures(c);
  std::string out = "<p>";
  if (paper)
    out +=
        "The paper's column is its validation RMS on control points measured with a laser rangefinder; compare it "
        "with <i>control vs measured</i>. ";
  out +=
      "<i>Control vs truth</i> uses the exact positions that only the simulator knows. A figure that the data cannot "
      "support (for example terms of degree 3 or more in y from reference points on three rows: see rank and "
      "condition number) is shown as " +
      std::string(kDash) + " with the reason in the note column.</p>\n";
  out += "<table class=\"table3\"><tr><th>model</th>";
  if (paper) out += "<th>paper: validation RMS (mm)</th>";
  out +=
      "<th>fit RMS (mm)</th><th>LOO RMS (mm)</th><th>control vs measured (mm)</th><th>control vs truth (mm)</th>"
      "<th>condition number</th><th>rank</th><th>note</th></tr>\n";
  const auto is_chosen = [&](const ModelFitReport& row) {
    return row.model == c.chosen.model && row.order == c.chosen.order;
  };
  for (const ModelFitReport* row : CalibrationRows(c)) {
    const std::string note = row->note.value_or("");
    const bool ch = is_chosen(*row);
    std::string tr = std::string(ch ? "<tr class=\"chosen\">" : "<tr>") + "<td class=\"text\">" +
                     HtmlEscape(ModelName(*row)) + (ch ? " (chosen)" : "") + "</td>";
    if (paper) tr += Cell(row->paper_control_rms_mm, "the paper has no figure for this model", true);
    for (const auto& v : {row->fit_rms_mm, row->loo_rms_mm, ControlRms(*row), ControlRmsTruth(*row)})
      tr += Cell(v, note, true);
    tr += row->condition_number ? fmt::format("<td>{:.3g}</td>", *row->condition_number) : Cell(std::nullopt, note);
    tr += "<td>" + std::to_string(row->rank) + "</td>";
    tr += "<td class=\"text\">" + HtmlEscape(note) + "</td></tr>\n";
    out += tr;
  }
  out += "</table>\n";
  return out;
}

std::string DriftTable(const RunReport& report) {
  const DriftReport& drift = report.evaluation.drift;
  const std::optional<TruthReport>& truth = report.truth;
  const std::string drift_note = drift.note.value_or("");
  const std::string no_truth = "no exact poses (not a simulation)";
  std::string out =
      "<table class=\"list\"><tr><th>figure</th><th>camera-measured</th><th>exact (true poses)</th>"
      "<th>measured − exact</th></tr>\n";
  // `relative`: also the difference in % (not for offsets, whose zero is arbitrary).
  const auto row = [&](const std::string& label, const std::optional<double>& m, const std::optional<double>& e,
                       bool has_exact, bool relative = true) {
    std::string diff = kDash;
    if (m && e) {
      diff = FormatDouble(*m - *e);
      if (relative && *e != 0) diff += fmt::format(" ({:+.1f}%)", 100.0 * (*m - *e) / *e);
    }
    out += "<tr><td class=\"text\">" + HtmlEscape(label) + "</td>" + Cell(m, drift_note) +
           (has_exact ? Cell(e, truth ? "" : no_truth) : "<td></td>") + "<td>" + diff + "</td></tr>\n";
  };
  const auto exact = [&](std::optional<double> TruthReport::*field) { return truth ? (*truth).*field : std::nullopt; };
  row("distance travelled (m)", drift.distance_m, truth ? std::optional<double>(truth->distance_m) : std::nullopt,
      true);
  row("drift rate k (mm/m)", drift.rate_mm_per_m, exact(&TruthReport::drift_rate_mm_per_m), true);
  {
    std::string text = kDash, covers;
    if (const auto& ci = drift.rate_ci95_mm_per_m) {
      text = "[" + FormatDouble((*ci)[0]) + ", " + FormatDouble((*ci)[1]) + "]";
      if (const auto k = exact(&TruthReport::drift_rate_mm_per_m))
        covers = *k >= (*ci)[0] && *k <= (*ci)[1] ? "covers the exact rate" : "misses the exact rate";
    }
    out += "<tr><td class=\"text\">95% interval of k, block bootstrap (mm/m)</td><td>" + text + "</td><td>" +
           HtmlEscape(covers) + "</td><td></td></tr>\n";
  }
  row("maximum error (mm)", drift.max_error_mm, exact(&TruthReport::max_error_mm), true);
  row("final error (mm)", drift.final_error_mm, exact(&TruthReport::final_error_mm), true);
  row("heading drift (deg/m)", drift.heading_rate_deg_per_m, exact(&TruthReport::heading_rate_deg_per_m), true);
  row("time offset camera − telemetry (s)", drift.time_offset_s, exact(&TruthReport::time_offset_s), true, false);
  out += "</table>\n";
  if (!drift_note.empty()) out += Note(drift_note);
  out += "<details><summary>other drift figures</summary>" +
         KeyValueTable(Json(drift), {},
                       {"distance_m", "rate_mm_per_m", "rate_ci95_mm_per_m", "max_error_mm", "final_error_mm",
                        "heading_rate_deg_per_m", "time_offset_s", "note"}) +
         "</details>\n";
  if (truth)
    out += "<details><summary>all exact (truth) figures</summary>" + KeyValueTable(Json(*truth)) + "</details>\n";
  return out;
}

// The robots of a group: one row each (its own evaluation is in robots/robot_ID/report.html) and
// one plot of every robot's camera track, from robots/robot_ID/errors.csv.
std::string RobotsSection(PlotMaker& maker, const fs::path& dir, const RunReport& report, std::size_t max_points) {
  const std::vector<RobotReport>& robots = *report.robots;
  std::string out =
      "<p>Each robot was matched to its own telemetry stream by its motion (docs/evaluation.md, \"Robots in a "
      "group\") and evaluated on its own: its page holds every figure.</p>\n"
      "<table class=\"list\"><tr><th>robot</th><th>tracks</th><th>association</th><th>confidence</th>"
      "<th>drift (mm/m)</th><th>exact (mm/m)</th><th>heading drift (deg/m)</th><th>exact (deg/m)</th>"
      "<th>camera vs truth RMS (mm)</th><th>LED height (mm)</th><th>fitted E_d</th><th>fitted "
      "E_b</th><th>note</th></tr>\n";
  RobotTracksPlot plot;
  if (report.field && report.field->width_mm > 0 && report.field->height_mm > 0)
    plot.field_size_mm = PlotPoint{report.field->width_mm, report.field->height_mm};
  for (const RobotReport& r : robots) {
    const std::string page = "robots/robot_" + std::to_string(r.robot_id);
    std::string ids;
    for (const int id : r.association.track_ids) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    const auto truth = [&](std::optional<double> RobotTruthReport::*field) {
      return r.truth ? (*r.truth).*field : std::nullopt;
    };
    const std::string note = r.note.value_or(r.association.note.value_or(""));
    out += "<tr><td class=\"text\"><a href=\"" + page + "/report.html\">" + std::to_string(r.robot_id) +
           "</a></td><td class=\"text\">" + HtmlEscape(ids) + "</td><td class=\"text\">" +
           HtmlEscape(r.association.method) + "</td>" + Cell(r.association.confidence, note, true) +
           Cell(r.drift.rate_mm_per_m, note, true) + Cell(truth(&RobotTruthReport::drift_rate_mm_per_m), "", true) +
           Cell(r.drift.heading_rate_deg_per_m, note, true) +
           Cell(truth(&RobotTruthReport::heading_rate_deg_per_m), "", true) +
           Cell(truth(&RobotTruthReport::camera_rms_mm), "", true) + Cell(truth(&RobotTruthReport::led_height_mm), "") +
           Cell(r.odometry_calibration.e_d, "") + Cell(r.odometry_calibration.e_b, "") + "<td class=\"text\">" +
           HtmlEscape(note) + "</td></tr>\n";
    const CsvInput in = ReadCsv(dir / page / "errors.csv", page + "/errors.csv");
    if (in.table && !MissingColumn(*in.table, {"x_ref_mm", "y_ref_mm"})) {
      const auto keep = Thinned(in.table->rows(), max_points);
      plot.robots.emplace_back("robot " + std::to_string(r.robot_id),
                               Pairs(Column(*in.table, "x_ref_mm"), Column(*in.table, "y_ref_mm"), keep));
    }
  }
  out += "</table>\n";
  const std::string caption = "Camera tracks of every robot on the floor";
  bool any = false;
  for (const auto& robot : plot.robots) any = any || !robot.second.empty();
  const Figure tracks =
      any ? maker.Make("robots", caption, [&](const std::string& plots) { PlotRobotTracks(plots, "robots", plot); })
          : maker.Skip("robots", caption, "no robot's errors.csv has positions");
  return out + FigureHtml(tracks);
}

std::string Section(const std::string& id, const std::string& title, const std::string& body) {
  return "<section id=\"" + HtmlEscape(id) + "\"><h2>" + HtmlEscape(title) + "</h2>\n" + body + "</section>\n";
}

// A section the page shows as a table of its fields (written by the section's own to_json).
template <typename Section>
std::string SectionTable(const std::optional<Section>& section, const std::string& key,
                         const std::vector<std::string>& first = {}) {
  return section ? KeyValueTable(Json(*section), first) : Note("report.json has no " + key + " section");
}

}  // namespace

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void WriteReportHtml(const std::string& dir, const RunReport& report) { WriteReportHtml(dir, report, {}); }

void WriteReportHtml(const std::string& dir, const nlohmann::json& report) {
  WriteReportHtml(dir, report.get<RunReport>(), {});
}

void WriteReportHtml(const std::string& dir, const RunReport& report, const ReportHtmlConfig& config) {
  const fs::path root(dir);
  fs::create_directories(root / "plots");
  PlotMaker maker(root / "plots", config.gnuplot);
  const ErrorsCsvFigures err = ErrorFigures(maker, root, report, config.max_plot_points);
  const Figure residuals = ResidualFigure(maker, root);
  const Figure rms = RmsFigure(maker, report);
  const Figure segments = SegmentFigure(maker, report);

  std::string title = "navcal report";
  if (report.scenario_name) title += ": " + *report.scenario_name;
  const EvaluationReport& evaluation = report.evaluation;

  std::string body;
  body += Section("summary", "Summary", Summary(report));
  const bool group = report.robots && report.robots->size() > 1;
  if (group)
    body += Section("robots", "Robots in the group", RobotsSection(maker, root, report, config.max_plot_points));

  std::string calib = Table3(report);
  if (report.calibration) {
    calib +=
        "<h3>Chosen model</h3>\n" + KeyValueTable(Json(report.calibration->chosen),
                                                  {"model", "order", "control_rms_truth_mm", "control_rms_mm",
                                                   "loo_rms_mm", "fit_rms_mm", "condition_number", "rank", "note"});
    calib += "<details><summary>other calibration figures</summary>" +
             KeyValueTable(Json(*report.calibration), {}, {"orders", "chosen", "points"}) + "</details>\n";
  }
  calib += FigureHtml(rms) + FigureHtml(residuals);
  const bool paper = report.calibration && HasPaperFigures(*report.calibration);
  body +=
      Section("calibration", paper ? "Floor calibration: the paper's Table 3 and ours" : "Floor calibration", calib);

  std::string drift =
      DriftTable(report) + FigureHtml(err.trajectories) + FigureHtml(err.error) + FigureHtml(err.heading);
  if (err.rows > err.plotted)
    drift += Note(fmt::format("errors.csv has {} rows; the plots show {} of them (every n-th, the last kept)", err.rows,
                              err.plotted));
  body += Section("drift", "Drift: camera-measured against exact", drift);

  std::string seg;
  if (!evaluation.segments.empty())
    seg = RenderObjectList(Json(evaluation.segments), false, 0,
                           {"length_m", "count", "translation_pct", "rotation_deg_per_m", "note"});
  else
    seg = Note("report.json has no segments");
  body += Section("segments", "Segment errors", seg + FigureHtml(segments));

  std::string re;
  if (!evaluation.reanchor.empty())
    re = "<p>How far and how long the robot can go before its odometry error first exceeds each bound.</p>\n" +
         RenderObjectList(Json(evaluation.reanchor), false, 0,
                          {"threshold_mm", "distance_m", "time_s", "predicted_distance_m", "note"});
  else
    re = Note("report.json has no reanchor figures");
  body += Section("reanchor", "Re-anchoring distance", re);

  body += Section("sync", "Clock synchronisation and latency",
                  KeyValueTable(Json(evaluation.sync), {"clock", "latency_s", "latency_signal", "time_offset_s"}));
  body += Section(
      "odometry", "Odometry calibration: before and after",
      KeyValueTable(Json(evaluation.odometry_calibration), {"drift_before_mm_per_m", "drift_after_mm_per_m",
                                                            "max_error_before_mm", "max_error_after_mm", "nominal"}));
  body += Section("gyro", "Gyro", KeyValueTable(Json(evaluation.gyro)));
  body += Section("telemetry", "Telemetry", SectionTable(report.telemetry, "telemetry", {"lines", "bad_lines"}));
  std::string timing = SectionTable(report.timing, "timing", {"simulated_s", "wall_s", "frames"});
  if (report.timing && report.timing->wall_s > 0)
    timing +=
        "<p>" +
        HtmlEscape(fmt::format("{:.1f}× faster than real time", report.timing->simulated_s / report.timing->wall_s)) +
        "</p>\n";
  body += Section("timing", "Timing", timing);

  // What the sections above do not show: the other evaluation sections, the recording's camera
  // counts, the radio, the inputs, and keys of other writers.
  Json rest = Json(report);
  for (const char* shown : {"calibration", "drift", "truth", "segments", "reanchor", "sync", "odometry_calibration",
                            "gyro", "telemetry", "timing", "scenario_name", "robots"})
    rest.erase(shown);
  if (!rest.empty()) body += Section("other", "Other results", RenderValue(rest, true, 1));

  std::string nav = "<nav>";
  if (group) nav += "<a href=\"#robots\">robots</a>";
  for (const auto& [id, label] : std::vector<std::pair<std::string, std::string>>{{"summary", "summary"},
                                                                                  {"calibration", "calibration"},
                                                                                  {"drift", "drift"},
                                                                                  {"segments", "segments"},
                                                                                  {"reanchor", "re-anchoring"},
                                                                                  {"sync", "sync"},
                                                                                  {"odometry", "odometry"},
                                                                                  {"gyro", "gyro"},
                                                                                  {"telemetry", "telemetry"},
                                                                                  {"timing", "timing"}})
    nav += "<a href=\"#" + id + "\">" + label + "</a>";
  nav += "</nav>\n";

  const std::string page = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
                           HtmlEscape(title) + "</title>\n<style>" + kCss + "</style>\n</head>\n<body>\n<h1>" +
                           HtmlEscape(title) + "</h1>\n" + nav + body +
                           "<p class=\"files\">Plots: plots/*.svg, each re-created by its plots/*.gp with gnuplot. "
                           "Numbers: report.json.</p>\n</body>\n</html>\n";
  core::WriteFileAtomic((root / "report.html").string(), page);
  if (!maker.first_error().empty())
    throw std::runtime_error("report.html written without plots: " + maker.first_error());
}

}  // namespace navcal::tools
