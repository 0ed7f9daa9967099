// navcal capture-points (--camera N | --video F) --floor POINTS.csv --out TABLE.csv [--frames 50]
//                       [--auto-after S] [--max-sd-px 0.5]
// The calibration workflow on hardware: for each reference floor point (x_mm,y_mm[,id]) the
// operator places the marker there and presses Enter (or, with --auto-after, the next period in
// which the marker holds still is taken); the centroid is averaged over the frames and the
// reference table px,py,x_mm,y_mm,id,pixel_sd_px for `navcal calibrate` is written.
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Core>

#include "core/base/atomic_file.hpp"
#include "core/base/csv.hpp"
#include "core/base/error.hpp"
#include "core/detection/marker_detector.hpp"
#include "core/io/frame_sources.hpp"
#include "tools/commands/command.hpp"
#include "tools/commands/frame_source_flags.hpp"
#include "tools/io/frame_source_options.hpp"

namespace navcal::tools {
namespace {

struct CapturePointsOptions {
  FrameSourceOptions frames_from;  ///< --camera or --video, with the camera options detect and track take
  std::string floor, out;
  int frames = 50;                     ///< frames averaged per point
  std::optional<double> auto_after_s;  ///< take still periods of at least this long, seconds
  double max_sd_px = 0.5;              ///< a steadier centroid than this, or the marker counts as moving, pixels
  double still_radius_px = 1.0;        ///< auto: the marker stays within this of a still period's first position
};

struct FloorPoint {
  std::string id;
  double x_mm = 0.0, y_mm = 0.0;
};

struct Capture {
  double px = 0.0, py = 0.0;
  double sd_px = 0.0;  ///< sqrt(var_x + var_y): RMS distance of the frames' centroids from their mean
  std::size_t frames = 0;
};

std::vector<FloorPoint> ReadFloorPoints(const std::string& path) {
  const auto table = core::CsvTable::Read(path);
  const auto x = table.RequireColumn("x_mm");
  const auto y = table.RequireColumn("y_mm");
  const auto id = table.FindColumn("id");
  std::vector<FloorPoint> points;
  for (std::size_t row = 0; row < table.rows(); ++row) {
    points.push_back(
        {id ? table.Field(row, *id) : std::to_string(row + 1), table.Number(row, x), table.Number(row, y)});
    if (points.back().id.empty()) {
      throw core::InputError(path + ":" + std::to_string(table.LineOf(row)) + ": column 'id' is empty");
    }
  }
  if (points.empty()) throw core::InputError(path + ": no points");
  return points;
}

Capture Average(const std::vector<Eigen::Vector2d>& px) {
  Capture c;
  c.frames = px.size();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : px) mean += p;
  mean /= static_cast<double>(px.size());
  double var = 0.0;
  for (const auto& p : px) var += (p - mean).squaredNorm();
  c.px = mean.x();
  c.py = mean.y();
  c.sd_px = px.size() > 1 ? std::sqrt(var / static_cast<double>(px.size() - 1)) : 0.0;
  return c;
}

class Capturer {
 public:
  explicit Capturer(const CapturePointsOptions& o) : o_(o), source_(OpenFrameSource(o.frames_from, "capture-points")) {}

  /// The next frame and its marker centroid (nullopt inside when the marker is missing); nullopt
  /// at the end of the source.
  std::optional<std::pair<double, std::optional<Eigen::Vector2d>>> Next() {
    auto frame = source_->Next();
    if (!frame) return std::nullopt;
    const core::DetectionResult found = detector_.Detect(core::ToGrey(frame->image));
    std::optional<Eigen::Vector2d> px;
    if (!found.markers.empty()) px = Eigen::Vector2d(found.markers.front().px, found.markers.front().py);
    return std::make_pair(frame->t_s, px);
  }

  /// Interactive: per point, wait for Enter, then average --frames frames; refuse and ask again
  /// when the marker is missing or moving.
  std::vector<Capture> Interactive(const std::vector<FloorPoint>& points) {
    std::vector<Capture> captures;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const FloorPoint& p = points[i];
      for (;;) {
        std::cerr << fmt::format("point {} ({} of {}) at x {} mm, y {} mm: place the marker there and press Enter\n",
                                 p.id, i + 1, points.size(), p.x_mm, p.y_mm);
        std::string answer;
        if (!std::getline(std::cin, answer)) {
          throw core::InputError(fmt::format("capture-points: input ended before point {} ({} of {} captured)", p.id,
                                             captures.size(), points.size()));
        }
        // A live camera holds a few frames from before the operator was ready.
        if (!o_.frames_from.camera.empty()) {
          for (int k = 0; k < 5; ++k) Next();
        }
        std::vector<Eigen::Vector2d> seen;
        int missing = 0;
        for (int k = 0; k < o_.frames; ++k) {
          const auto f = Next();
          if (!f) throw core::InputError(fmt::format("{}: ended before point {}", Describe(), p.id));
          if (f->second) {
            seen.push_back(*f->second);
          } else {
            ++missing;
          }
        }
        if (missing > 0) {
          std::cerr << fmt::format("  refused: marker missing in {} of {} frames; try again\n", missing, o_.frames);
          continue;
        }
        const Capture c = Average(seen);
        if (c.sd_px > o_.max_sd_px) {
          std::cerr << fmt::format("  refused: marker moving (centroid sd {:.2f} px > {:.2f} px); try again\n", c.sd_px,
                                   o_.max_sd_px);
          continue;
        }
        std::cerr << fmt::format("  point {}: pixel ({:.3f}, {:.3f}), sd {:.3f} px over {} frames\n", p.id, c.px, c.py,
                                 c.sd_px, c.frames);
        captures.push_back(c);
        break;
      }
    }
    return captures;
  }

  /// --auto-after S: the still periods of the marker in order, one per point. A still period is
  /// a run of consecutive frames with the marker within still_radius_px of the run's first
  /// position, lasting at least S; its central frames (a tenth trimmed at each end, at most
  /// --frames) are averaged.
  std::vector<Capture> Automatic(const std::vector<FloorPoint>& points, double still_s) {
    std::vector<Capture> captures;
    std::vector<Eigen::Vector2d> run;
    std::vector<double> run_t;
    auto close_run = [&] {
      if (run.size() >= 2 && captures.size() < points.size()) {
        const double span = run_t.back() - run_t.front();
        const double duration = span + span / static_cast<double>(run.size() - 1);  // frames x period
        if (duration >= still_s) {
          const std::size_t trim = run.size() / 10;
          std::size_t n = run.size() - 2 * trim;
          n = std::min<std::size_t>(n, static_cast<std::size_t>(o_.frames));
          const std::size_t first = (run.size() - n) / 2;
          const Capture c = Average(std::vector<Eigen::Vector2d>(run.begin() + static_cast<std::ptrdiff_t>(first),
                                                                 run.begin() + static_cast<std::ptrdiff_t>(first + n)));
          const FloorPoint& p = points[captures.size()];
          if (c.sd_px > o_.max_sd_px) {
            std::cerr << fmt::format("still period at {:.2f} s refused: centroid sd {:.2f} px > {:.2f} px\n",
                                     run_t.front(), c.sd_px, o_.max_sd_px);
          } else {
            std::cerr << fmt::format(
                "point {}: pixel ({:.3f}, {:.3f}), sd {:.3f} px over {} frames ({:.2f}-{:.2f} s)\n", p.id, c.px, c.py,
                c.sd_px, c.frames, run_t.front(), run_t.back());
            captures.push_back(c);
          }
        }
      }
      run.clear();
      run_t.clear();
    };
    while (captures.size() < points.size()) {
      const auto f = Next();
      if (!f) break;
      const auto& px = f->second;
      if (px && !run.empty() && (*px - run.front()).norm() <= o_.still_radius_px) {
        run.push_back(*px);
        run_t.push_back(f->first);
        continue;
      }
      close_run();
      if (px) {
        run.push_back(*px);
        run_t.push_back(f->first);
      }
    }
    close_run();
    if (captures.size() < points.size()) {
      throw core::InputError(fmt::format("{}: {} still periods of at least {} s found, {} has {} points", Describe(),
                                         captures.size(), still_s, o_.floor, points.size()));
    }
    return captures;
  }

  std::string Describe() const { return source_->Describe(); }

 private:
  const CapturePointsOptions& o_;
  std::unique_ptr<core::FrameSource> source_;
  core::MarkerDetector detector_;
};

int RunCapturePoints(const CapturePointsOptions& o) {
  if (o.frames < 2) throw core::InputError("--frames: must be at least 2, got " + std::to_string(o.frames));
  if (o.auto_after_s && !(*o.auto_after_s > 0)) throw core::InputError("--auto-after: must be > 0 seconds");
  if (!(o.max_sd_px > 0)) throw core::InputError("--max-sd-px: must be > 0");
  if (!(o.still_radius_px > 0)) throw core::InputError("--still-radius-px: must be > 0");
  const std::vector<FloorPoint> points = ReadFloorPoints(o.floor);
  Capturer capturer(o);
  const std::vector<Capture> captures =
      o.auto_after_s ? capturer.Automatic(points, *o.auto_after_s) : capturer.Interactive(points);
  std::ostringstream out;
  out << "px,py,x_mm,y_mm,id,pixel_sd_px\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Capture& c = captures[i];
    out << fmt::format("{:.4f},{:.4f},{},{},{},{:.4f}\n", c.px, c.py, points[i].x_mm, points[i].y_mm,
                       core::CsvEscape(points[i].id), c.sd_px);
  }
  core::WriteFileAtomic(o.out, out.str());
  std::cout << fmt::format("capture-points: {} points from {} written to {}\n", points.size(), capturer.Describe(),
                           o.out);
  return 0;
}

}  // namespace

void AddCapturePointsCommand(CLI::App& app, CommandRun* run) {
  auto options = std::make_shared<CapturePointsOptions>();
  CLI::App* cmd = app.add_subcommand("capture-points", Describe("capture-points"));
  AddFrameSourceFlags(cmd, options->frames_from, false);
  cmd->add_option("--floor", options->floor, "reference floor points: CSV x_mm,y_mm[,id]")->required();
  cmd->add_option("--out", options->out, "reference table for navcal calibrate (px,py,x_mm,y_mm,id,pixel_sd_px)")
      ->required();
  cmd->add_option("--frames", options->frames, "frames averaged per point");
  cmd->add_option("--auto-after", options->auto_after_s,
                  "no prompts: take each next period of at least S seconds in which the marker holds still");
  cmd->add_option("--max-sd-px", options->max_sd_px, "refuse a point whose centroid wobbles more than this, pixels");
  cmd->add_option("--still-radius-px", options->still_radius_px,
                  "--auto-after: a still marker stays within this of where the period began, pixels");
  cmd->callback([options, run] {
    if (options->frames_from.camera.empty() && options->frames_from.video.empty()) {
      throw CLI::ValidationError("capture-points", "give --camera N or --video F");
    }
    *run = [options] { return RunCapturePoints(*options); };
  });
}

}  // namespace navcal::tools
