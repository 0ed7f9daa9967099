#include "tools/report/plots.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include "core/base/atomic_file.hpp"

extern char** environ;

namespace navcal::tools {
namespace {

// Colours of the paper's Fig. 4: camera blue, odometry red.
constexpr const char* kBlue = "#1f4fd8";
constexpr const char* kRed = "#d62728";
constexpr const char* kGreen = "#2ca02c";
constexpr const char* kOrange = "#ff7f0e";
constexpr const char* kPurple = "#9467bd";
constexpr const char* kGrey = "#404040";

std::string Number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string("NaN"); }

std::string Datablock(const PlotData& d) {
  std::string out = "$" + d.name + " << EOD\n";
  for (const auto& row : d.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) out += (i ? " " : "") + Number(row[i]);
    out += "\n";
  }
  return out + "EOD\n";
}

PlotData Block(const std::string& name, const std::vector<PlotPoint>& points) {
  PlotData d{name, {}};
  d.rows.reserve(points.size());
  for (const auto& p : points) d.rows.push_back({p.x, p.y});
  return d;
}

// What a gnuplot run gave: its exit status, what it wrote on stdout (the SVG) and on stderr.
struct SpawnResult {
  int status = 0;
  std::string out;
  std::string messages;
};

// Runs `executable` in `dir` with `script` on its stdin; stdout and stderr are read apart.
// posix_spawn with addchdir keeps the caller's working directory untouched (threads may share it);
// the script sits in an anonymous memory file, so that running it needs no disk.
SpawnResult Spawn(const std::string& executable, const std::string& dir, const std::string& script) {
  const int input = ::memfd_create("navcal-plot.gp", MFD_CLOEXEC);
  if (input < 0) throw std::runtime_error(std::string("gnuplot: memfd_create: ") + std::strerror(errno));
  for (std::size_t done = 0; done < script.size();) {
    const ssize_t n = ::write(input, script.data() + done, script.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = errno;
      ::close(input);
      throw std::runtime_error(std::string("gnuplot: script: ") + std::strerror(error));
    }
    done += static_cast<std::size_t>(n);
  }
  ::lseek(input, 0, SEEK_SET);
  int out_fds[2], err_fds[2];
  if (::pipe2(out_fds, O_CLOEXEC) != 0) {
    ::close(input);
    throw std::runtime_error(std::string("gnuplot: pipe: ") + std::strerror(errno));
  }
  if (::pipe2(err_fds, O_CLOEXEC) != 0) {
    const int error = errno;
    for (const int fd : {input, out_fds[0], out_fds[1]}) ::close(fd);
    throw std::runtime_error(std::string("gnuplot: pipe: ") + std::strerror(error));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  posix_spawn_file_actions_adddup2(&actions, input, 0);
  posix_spawn_file_actions_adddup2(&actions, out_fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_fds[1], 2);
  std::vector<std::string> args = {executable};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, executable.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  for (const int fd : {input, out_fds[1], err_fds[1]}) ::close(fd);
  if (rc != 0) {
    ::close(out_fds[0]);
    ::close(err_fds[0]);
    if (rc == ENOENT)
      throw std::runtime_error("gnuplot not found: '" + executable +
                               "' is not on PATH (install Debian's gnuplot-nox) — needed for the report's plots");
    throw std::runtime_error("cannot run '" + executable + "': " + std::strerror(rc));
  }
  // Both pipes at once: a child blocked on a full stderr pipe would never finish its stdout.
  SpawnResult result;
  pollfd fds[2] = {{out_fds[0], POLLIN, 0}, {err_fds[0], POLLIN, 0}};
  std::string* sinks[2] = {&result.out, &result.messages};
  char buf[65536];
  for (int open = 2; open > 0;) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      const ssize_t n = ::read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        if (i == 0 || sinks[i]->size() < 16384) sinks[i]->append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open;
      }
    }
  }
  for (const auto& f : fds)
    if (f.fd >= 0) ::close(f.fd);
  while (::waitpid(pid, &result.status, 0) < 0 && errno == EINTR) {
  }
  return result;
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// Axis padding so lines do not sit on the frame.
std::pair<double, double> Padded(double lo, double hi, double fraction) {
  if (!(hi > lo)) return {lo - 1.0, hi + 1.0};
  const double pad = (hi - lo) * fraction;
  return {lo - pad, hi + pad};
}

}  // namespace

std::string GnuplotQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'')
      out += "''";
    else if (c == '\n')
      out += ' ';
    else
      out += c;
  }
  return out + "'";
}

std::string RunGnuplot(const std::string& dir, const std::string& name, const std::vector<PlotData>& data,
                       const std::string& commands, const GnuplotConfig& config) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const std::string script_name = name + ".gp";
  const std::string svg_name = name + ".svg";
  std::string script = "# navcal report plot '" + name + "'. Re-create " + svg_name + " with: gnuplot " + script_name +
                       "\n"
                       "set terminal svg size 800,600 dynamic enhanced font 'sans,12'\n"
                       "set encoding utf8\n"
                       "set output " +
                       GnuplotQuote(svg_name) + "\n";
  for (const auto& d : data) script += Datablock(d);
  script += commands;
  if (!script.empty() && script.back() != '\n') script += "\n";
  script += "unset output\n";
  const fs::path script_path = fs::path(dir) / script_name;
  const fs::path svg_path = fs::path(dir) / svg_name;
  core::WriteFileAtomic(script_path.string(), script);
  std::error_code ec;
  fs::remove(svg_path, ec);
  // gnuplot is run on the same script with its output on stdout, and navcal writes the SVG
  // atomically: gnuplot ignores write errors (a full disk left a cut SVG and exit status 0).
  const std::string to_file = "set output " + GnuplotQuote(svg_name) + "\n";
  std::string to_stdout = script;
  to_stdout.replace(to_stdout.find(to_file), to_file.size(), "set output\n");
  const SpawnResult run = Spawn(config.executable, dir, to_stdout);
  if (!WIFEXITED(run.status) || WEXITSTATUS(run.status) != 0) {
    const std::string how = WIFEXITED(run.status) ? fmt::format("exited with status {}", WEXITSTATUS(run.status))
                                                  : std::string("was killed by a signal");
    throw std::runtime_error("gnuplot " + how + " on " + script_path.string() + ": " + Trim(run.messages));
  }
  if (run.out.find("<svg") == std::string::npos || !Trim(run.out).ends_with("</svg>")) {
    throw std::runtime_error("gnuplot wrote no complete SVG for " + script_path.string() + ": " + Trim(run.messages));
  }
  core::WriteFileAtomic(svg_path.string(), run.out);
  return svg_path.string();
}

namespace {

// One path of a floor plot: its points, colour and legend.
struct FloorSeries {
  std::string block;  // datablock name
  const std::vector<PlotPoint>* points;
  std::string colour;
  std::string label;
};

// Paths on the field outline, mm, equal axis scale, a dot at the first path's start.
std::string PlotFloorPaths(const std::string& dir, const std::string& name, const std::string& title,
                           const std::vector<FloorSeries>& paths, const std::optional<PlotPoint>& field_size_mm,
                           const GnuplotConfig& config) {
  std::vector<PlotData> data;
  std::string series;
  const auto add = [&](const std::string& s) { series += (series.empty() ? "plot " : ", \\\n     ") + s; };
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  const auto extend = [&](const PlotPoint& p) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return;
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  };
  for (const auto& path : paths)
    for (const auto& p : *path.points) extend(p);
  if (field_size_mm) {
    const PlotPoint f = *field_size_mm;
    extend({0.0, 0.0});
    extend(f);
    data.push_back(Block("field", {{0, 0}, {f.x, 0}, {f.x, f.y}, {0, f.y}, {0, 0}}));
    add(fmt::format("$field using 1:2 with lines lc rgb '{}' lw 2 title 'field outline ({} × {} mm)'", kGrey,
                    Number(f.x), Number(f.y)));
  }
  const std::vector<PlotPoint>* first = nullptr;
  for (const auto& path : paths) {
    if (path.points->empty()) continue;
    if (!first) first = path.points;
    data.push_back(Block(path.block, *path.points));
    add(fmt::format("${} using 1:2 with lines lc rgb '{}' lw 2 title {} noenhanced", path.block, path.colour,
                    GnuplotQuote(path.label)));
  }
  if (!first) throw std::invalid_argument("PlotFloorPaths: no points");
  data.push_back(Block("start", {first->front()}));
  add("$start using 1:2 with points pt 7 ps 1.2 lc rgb 'black' title 'start'");
  const auto [xa, xb] = Padded(x0, x1, 0.04);
  const auto [ya, yb] = Padded(y0, y1, 0.04);
  const std::string commands = fmt::format(
      "set title {}\n"
      "set xlabel 'floor x (mm)'\n"
      "set ylabel 'floor y (mm)'\n"
      "set size ratio -1\n"
      "set grid\n"
      "set key below horizontal\n"
      "set xrange [{}:{}]\n"
      "set yrange [{}:{}]\n{}\n",
      GnuplotQuote(title), Number(xa), Number(xb), Number(ya), Number(yb), series);
  return RunGnuplot(dir, name, data, commands, config);
}

}  // namespace

std::string PlotTrajectories(const std::string& dir, const std::string& name, const TrajectoryPlot& plot,
                             const GnuplotConfig& config) {
  if (plot.reference_mm.empty() && plot.estimate_mm.empty()) throw std::invalid_argument("PlotTrajectories: no points");
  return PlotFloorPaths(dir, name, "Trajectories on the floor: camera against odometry",
                        {{"reference", &plot.reference_mm, kBlue, plot.reference_label},
                         {"estimate", &plot.estimate_mm, kRed, plot.estimate_label}},
                        plot.field_size_mm, config);
}

std::string PlotRobotTracks(const std::string& dir, const std::string& name, const RobotTracksPlot& plot,
                            const GnuplotConfig& config) {
  // Colours that stay apart for up to eight robots, then repeat.
  static const char* const kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                         "#ff7f0e", "#17becf", "#8c564b", "#e377c2"};
  std::vector<FloorSeries> paths;
  for (std::size_t i = 0; i < plot.robots.size(); ++i)
    paths.push_back({"robot" + std::to_string(i + 1), &plot.robots[i].second, kPalette[i % 8], plot.robots[i].first});
  return PlotFloorPaths(dir, name, "Camera tracks of every robot on the floor", paths, plot.field_size_mm, config);
}

std::string PlotErrorVsDistance(const std::string& dir, const std::string& name, const ErrorPlot& plot,
                                const GnuplotConfig& config) {
  if (plot.error_mm.empty()) throw std::invalid_argument("PlotErrorVsDistance: no points");
  double s_max = 0.0;
  for (const auto& p : plot.error_mm)
    if (std::isfinite(p.x)) s_max = std::max(s_max, p.x);
  std::vector<PlotData> data;
  std::string series;
  const auto add = [&](const std::string& s) { series += (series.empty() ? "plot " : ", \\\n     ") + s; };
  if (plot.rate_mm_per_m && plot.rate_lo_mm_per_m && plot.rate_hi_mm_per_m) {
    const double lo = *plot.rate_lo_mm_per_m, hi = *plot.rate_hi_mm_per_m;
    data.push_back({"band", {{0.0, 0.0, 0.0}, {s_max, lo * s_max, hi * s_max}}});
    add(
        fmt::format("$band using 1:2:3 with filledcurves fc rgb '{}' fs transparent solid 0.2 noborder "
                    "title '95% interval of k: [{:.3f}, {:.3f}] mm/m'",
                    kBlue, lo, hi));
  }
  data.push_back(Block("error", plot.error_mm));
  add(fmt::format("$error using 1:2 with lines lc rgb '{}' lw 1.5 title 'position error'", kRed));
  if (plot.rate_mm_per_m) {
    const double k = *plot.rate_mm_per_m;
    data.push_back({"drift", {{0.0, 0.0}, {s_max, k * s_max}}});
    add(fmt::format("$drift using 1:2 with lines lc rgb '{}' lw 2 dt 2 title 'drift line k·s, k = {:.3f} mm/m'", kBlue,
                    k));
  }
  const std::string commands = fmt::format(
      "set title 'Position error against distance travelled'\n"
      "set xlabel 'distance travelled (m)'\n"
      "set ylabel 'position error (mm)'\n"
      "set grid\n"
      "set key top left box opaque\n"
      "set xrange [0:{}]\n"
      "set yrange [0:*]\n{}\n",
      Number(s_max > 0 ? s_max : 1.0), series);
  return RunGnuplot(dir, name, data, commands, config);
}

std::string PlotHeadingError(const std::string& dir, const std::string& name, const HeadingPlot& plot,
                             const GnuplotConfig& config) {
  if (plot.error_deg.empty()) throw std::invalid_argument("PlotHeadingError: no points");
  double s_max = 0.0;
  for (const auto& p : plot.error_deg)
    if (std::isfinite(p.x)) s_max = std::max(s_max, p.x);
  std::vector<PlotData> data = {Block("heading", plot.error_deg)};
  std::string series = fmt::format("plot $heading using 1:2 with lines lc rgb '{}' lw 1.5 title 'heading error'", kRed);
  if (plot.rate_deg_per_m) {
    const double k = *plot.rate_deg_per_m;
    data.push_back({"drift", {{0.0, 0.0}, {s_max, k * s_max}}});
    series += fmt::format(
        ", \\\n     $drift using 1:2 with lines lc rgb '{}' lw 2 dt 2 title 'heading drift {:.4f} deg/m'", kBlue, k);
  }
  const std::string commands = fmt::format(
      "set title 'Heading error against distance travelled'\n"
      "set xlabel 'distance travelled (m)'\n"
      "set ylabel 'heading error (deg)'\n"
      "set grid\n"
      "set key top left box opaque\n"
      "set xrange [0:{}]\n{}\n",
      Number(s_max > 0 ? s_max : 1.0), series);
  return RunGnuplot(dir, name, data, commands, config);
}

std::string PlotCalibrationResiduals(const std::string& dir, const std::string& name, const ResidualPlot& plot,
                                     const GnuplotConfig& config) {
  if (plot.reference.empty() && plot.control.empty())
    throw std::invalid_argument("PlotCalibrationResiduals: no points");
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  PlotData inliers{"reference", {}}, outliers{"outliers", {}}, control{"control", {}};
  for (const auto* list : {&plot.reference, &plot.control}) {
    for (const auto& a : *list) {
      for (const double x : {a.px, a.px + a.dx_px}) x0 = std::min(x0, x), x1 = std::max(x1, x);
      for (const double y : {a.py, a.py + a.dy_px}) y0 = std::min(y0, y), y1 = std::max(y1, y);
      PlotData& target = list == &plot.control ? control : (a.outlier ? outliers : inliers);
      target.rows.push_back({a.px, a.py, a.dx_px, a.dy_px});
    }
  }
  std::vector<PlotData> data;
  std::string series;
  const auto add = [&](const PlotData& d, const char* colour, const std::string& title) {
    if (d.rows.empty()) return;
    data.push_back(d);
    series += (series.empty() ? "plot " : ", \\\n     ");
    series += fmt::format(
        "${0} using 1:2 with points pt 7 ps 0.6 lc rgb '{1}' notitle, \\\n"
        "     ${0} using 1:2:3:4 with vectors head filled size screen 0.012,20 lw 2 lc rgb '{1}' title '{2}'",
        d.name, colour, title);
  };
  add(inliers, kBlue, "reference point residual (model - measured)");
  add(outliers, kRed, "reference point, outlier (excluded from the fit)");
  add(control, kGreen, "control point error");
  // Margins of about 40 px so that arrows near the edge stay inside; pixel-square axes. The y range
  // is given high:low (gnuplot 5.4 ignores `reverse` on an explicit range): image y points down.
  const std::string commands = fmt::format(
      "set title 'Calibration residuals over the image (a 40 px arrow is {:.3g} mm)'\n"
      "set xlabel 'image x (px)'\n"
      "set ylabel 'image y (px), downward'\n"
      "set size ratio -1\n"
      "set grid\n"
      "set key below vertical\n"
      "set xrange [{}:{}]\n"
      "set yrange [{}:{}]\n{}\n",
      plot.mm_per_40_px, Number(x0 - 40), Number(x1 + 40), Number(y1 + 40), Number(y0 - 40), series);
  return RunGnuplot(dir, name, data, commands, config);
}

std::string PlotRmsByOrder(const std::string& dir, const std::string& name, const RmsByOrderPlot& plot,
                           const GnuplotConfig& config) {
  std::vector<PlotData> data;
  std::string series;
  double x0 = INFINITY, x1 = -INFINITY;
  const char* colours[] = {kBlue, kGreen, kOrange, kPurple};
  const auto add = [&](const RmsSeries& s, const std::string& name_in_script, const std::string& style) {
    PlotData d{name_in_script, {}};
    for (const auto& p : s.points)
      if (std::isfinite(p.x) && std::isfinite(p.y) && p.y > 0) {
        d.rows.push_back({p.x, p.y});
        x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
      }
    if (d.rows.empty()) return;
    data.push_back(d);
    series += (series.empty() ? "plot " : ", \\\n     ");
    series += fmt::format("${} using 1:2 {} title {} noenhanced", name_in_script, style, GnuplotQuote(s.label));
  };
  // Distinct point types and widths so that coinciding series (control vs measured and vs truth
  // often agree) stay visible: wider lines first, thinner ones with open points on top.
  const char* points[] = {"pt 7 ps 1 lw 2", "pt 9 ps 1.2 lw 2", "pt 13 ps 1.6 lw 4", "pt 6 ps 1.3 lw 1.5"};
  for (std::size_t i = 0; i < plot.series.size(); ++i)
    add(plot.series[i], fmt::format("ours{}", i),
        fmt::format("with linespoints {} lc rgb '{}'", points[i % 4], colours[i % 4]));
  add(plot.paper, "paper", fmt::format("with linespoints pt 5 ps 1.3 lw 2 dt 2 lc rgb '{}'", kRed));
  if (series.empty()) throw std::invalid_argument("PlotRmsByOrder: no positive figure");
  if (plot.chosen_rms_mm && *plot.chosen_rms_mm > 0) {
    data.push_back({"chosen", {{x0 - 0.5, *plot.chosen_rms_mm}, {x1 + 0.5, *plot.chosen_rms_mm}}});
    series += fmt::format(", \\\n     $chosen using 1:2 with lines lw 2 dt 3 lc rgb 'black' title {} noenhanced",
                          GnuplotQuote(plot.chosen_label));
  }
  const std::string commands = fmt::format(
      "set title 'Floor calibration RMS by polynomial order'\n"
      "set xlabel 'polynomial order'\n"
      "set ylabel 'RMS (mm), log scale'\n"
      "set logscale y\n"
      "set grid xtics ytics mytics\n"
      "set xtics 1\n"
      "set key top left box opaque\n"
      "set xrange [{}:{}]\n{}\n",
      Number(x0 - 0.5), Number(x1 + 0.5), series);
  return RunGnuplot(dir, name, data, commands, config);
}

std::string PlotSegments(const std::string& dir, const std::string& name, const SegmentPlot& plot,
                         const GnuplotConfig& config) {
  if (plot.translation_pct.empty()) throw std::invalid_argument("PlotSegments: no points");
  // Explicit ranges from 0 with 15% headroom on both y axes, so neither line runs along the top.
  const auto top = [](const std::vector<PlotPoint>& points) {
    double m = 0.0;
    for (const auto& p : points)
      if (std::isfinite(p.y)) m = std::max(m, p.y);
    return m > 0 ? 1.15 * m : 1.0;
  };
  std::vector<PlotData> data = {Block("translation", plot.translation_pct)};
  std::string series = fmt::format(
      "plot $translation using 1:2 with linespoints pt 7 lw 2 lc rgb '{}' title 'translation error (%)'", kBlue);
  std::string axes;
  if (!plot.rotation_deg_per_m.empty()) {
    data.push_back(Block("rotation", plot.rotation_deg_per_m));
    series += fmt::format(
        ", \\\n     $rotation using 1:2 axes x1y2 with linespoints pt 5 lw 2 lc rgb '{}' "
        "title 'rotation error (deg/m, right axis)'",
        kRed);
    axes = fmt::format("set y2label 'rotation error (deg/m)'\nset y2tics\nset ytics nomirror\nset y2range [0:{}]\n",
                       Number(top(plot.rotation_deg_per_m)));
  }
  const std::string commands = fmt::format(
      "set title 'Segment errors (KITTI style): mean over all segments of each length'\n"
      "set xlabel 'segment length (m)'\n"
      "set ylabel 'translation error (%)'\n"
      "set grid\n"
      "set key below horizontal\n"
      "set offsets graph 0.05, graph 0.05, 0, 0\n"
      "set yrange [0:{}]\n{}{}\n",
      Number(top(plot.translation_pct)), axes, series);
  return RunGnuplot(dir, name, data, commands, config);
}

}  // namespace navcal::tools
