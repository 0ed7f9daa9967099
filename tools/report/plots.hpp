#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace navcal::tools {

/// How gnuplot is run for the report's plots.
struct GnuplotConfig {
  std::string executable = "gnuplot";  ///< program name searched on PATH, or a path; Debian: gnuplot-nox
};

/// A named table of numbers written into a script as the inline datablock `$name` (one row a line),
/// so that the .gp file re-creates its plot on its own.
struct PlotData {
  std::string name;                       ///< datablock name without the `$`, e.g. "error"
  std::vector<std::vector<double>> rows;  ///< non-finite values are written as NaN (gnuplot skips them)
};

/// Writes DIR/NAME.gp (svg terminal 800 × 600, output NAME.svg, the datablocks, then `commands`),
/// runs gnuplot on the same script with its output on stdout and DIR as its working directory
/// (never the caller's), and writes DIR/NAME.svg atomically. Returns the svg path. Throws
/// std::runtime_error naming the script when gnuplot is missing, exits non-zero (its messages
/// included) or gives no complete SVG, or naming the file with the reason when a write fails; a
/// failed plot leaves no svg.
std::string RunGnuplot(const std::string& dir, const std::string& name, const std::vector<PlotData>& data,
                       const std::string& commands, const GnuplotConfig& config = {});

/// `text` as a gnuplot single-quoted string literal (a quote doubled).
std::string GnuplotQuote(const std::string& text);

/// A point of a plotted series in the plot's units.
struct PlotPoint {
  double x = 0.0;
  double y = 0.0;
};

/// Plot 1: reference (camera, blue) and estimate (odometry, red) paths on the field outline, mm,
/// equal axis scale.
struct TrajectoryPlot {
  std::vector<PlotPoint> reference_mm;      ///< floor frame, mm
  std::vector<PlotPoint> estimate_mm;       ///< floor frame (after alignment), mm
  std::optional<PlotPoint> field_size_mm;   ///< field rectangle from (0, 0), e.g. 2230 × 1630 mm
  std::string reference_label = "camera";   ///< legend text (plain, not gnuplot markup)
  std::string estimate_label = "odometry";  ///< legend text
};
/// Draws plot 1 into DIR/NAME.svg; needs a non-empty reference or estimate.
std::string PlotTrajectories(const std::string& dir, const std::string& name, const TrajectoryPlot& plot,
                             const GnuplotConfig& config = {});

/// The camera tracks of every robot of a group on the field outline, one colour a robot.
struct RobotTracksPlot {
  std::vector<std::pair<std::string, std::vector<PlotPoint>>> robots;  ///< legend text, floor path in mm
  std::optional<PlotPoint> field_size_mm;
};
/// Draws the robots' tracks into DIR/NAME.svg; needs at least one non-empty path.
std::string PlotRobotTracks(const std::string& dir, const std::string& name, const RobotTracksPlot& plot,
                            const GnuplotConfig& config = {});

/// Plot 2: position error against distance travelled with the drift line k·s and its 95% band.
struct ErrorPlot {
  std::vector<PlotPoint> error_mm;         ///< x: distance travelled, m; y: position error, mm
  std::optional<double> rate_mm_per_m;     ///< k; no line when absent
  std::optional<double> rate_lo_mm_per_m;  ///< lower 95% bound of k; no band unless both bounds
  std::optional<double> rate_hi_mm_per_m;  ///< upper 95% bound of k
};
/// Draws plot 2; needs a non-empty error series.
std::string PlotErrorVsDistance(const std::string& dir, const std::string& name, const ErrorPlot& plot,
                                const GnuplotConfig& config = {});

/// Plot 3: heading error against distance, with the heading drift line when known.
struct HeadingPlot {
  std::vector<PlotPoint> error_deg;      ///< x: distance travelled, m; y: heading error, degrees
  std::optional<double> rate_deg_per_m;  ///< heading drift rate; no line when absent
};
/// Draws plot 3; needs a non-empty series.
std::string PlotHeadingError(const std::string& dir, const std::string& name, const HeadingPlot& plot,
                             const GnuplotConfig& config = {});

/// One residual arrow of plot 4, already in image pixels.
struct ResidualArrow {
  double px = 0.0;       ///< arrow foot, image x, px
  double py = 0.0;       ///< arrow foot, image y (down), px
  double dx_px = 0.0;    ///< drawn arrow, image x, px (scaled)
  double dy_px = 0.0;    ///< drawn arrow, image y, px (scaled)
  bool outlier = false;  ///< drawn in another colour
};
/// Plot 4: calibration residual vectors over the image (y axis downward).
struct ResidualPlot {
  std::vector<ResidualArrow> reference;  ///< reference points (model - measured)
  std::vector<ResidualArrow> control;    ///< control points (error against the measured position)
  double mm_per_40_px = 0.0;             ///< residual length that a 40 px arrow stands for (title)
};
/// Draws plot 4; needs at least one arrow.
std::string PlotCalibrationResiduals(const std::string& dir, const std::string& name, const ResidualPlot& plot,
                                     const GnuplotConfig& config = {});

/// A named series of plot 5.
struct RmsSeries {
  std::string label;              ///< legend text
  std::vector<PlotPoint> points;  ///< x: polynomial order; y: RMS, mm (> 0; others are dropped)
};
/// Plot 5: RMS by polynomial order, log y, ours and the paper's.
struct RmsByOrderPlot {
  std::vector<RmsSeries> series;        ///< ours (fit, LOO, control, control vs truth)
  RmsSeries paper;                      ///< the paper's Table 3 validation RMS
  std::optional<double> chosen_rms_mm;  ///< the chosen model's figure as a horizontal line
  std::string chosen_label;             ///< its legend text
};
/// Draws plot 5; needs at least one positive point.
std::string PlotRmsByOrder(const std::string& dir, const std::string& name, const RmsByOrderPlot& plot,
                           const GnuplotConfig& config = {});

/// Plot 6: KITTI-style segment errors against segment length.
struct SegmentPlot {
  std::vector<PlotPoint> translation_pct;     ///< x: segment length, m; y: translation error, %
  std::vector<PlotPoint> rotation_deg_per_m;  ///< x: segment length, m; y: deg/m (right axis); may be empty
};
/// Draws plot 6; needs a non-empty translation series.
std::string PlotSegments(const std::string& dir, const std::string& name, const SegmentPlot& plot,
                         const GnuplotConfig& config = {});

}  // namespace navcal::tools
