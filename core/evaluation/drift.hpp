#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/base/pose2.hpp"

namespace navcal::core {

/// Which definition the segment errors follow.
enum class SegmentDefinition {
  kNavcal,  ///< lab-sized `segment_lengths_m`, a start every `segment_step_m` of chord path length, in the plane
  kKitti,   ///< the KITTI odometry devkit: 100..800 m, a start every 10 frames, 3-D poses
};

/// The KITTI devkit's segment lengths (evaluate_odometry.cpp), metres.
inline const std::vector<double> kKittiSegmentLengthsM = {100, 200, 300, 400, 500, 600, 700, 800};
/// The KITTI devkit's distance between segment starts, frames ("every second" at 10 Hz).
inline constexpr std::size_t kKittiStepFrames = 10;

struct DriftConfig {
  SegmentDefinition segment_definition = SegmentDefinition::kNavcal;  ///< kKitti ignores the segment_* fields below
  std::vector<double> segment_lengths_m = {0.5, 1.0, 2.0, 3.0, 5.0, 7.5, 10.0};  ///< KITTI-style lengths, metres
  double segment_step_m = 0.1;             ///< distance between segment starts, metres
  double segment_heading_window_m = 0.25;  ///< no heading: rotation at a segment start fitted over +-this path, metres
  std::vector<double> reanchor_thresholds_m = {0.010, 0.020, 0.050};  ///< error bounds, metres
  int bootstrap_replicates = 1000;                                    ///< block-bootstrap resamples of the drift slope
  int bootstrap_blocks = 20;                ///< the path is resampled as this many blocks (circular blocks)
  std::uint64_t bootstrap_seed = 20170137;  ///< fixed: the same data gives the same interval
  double min_distance_m = 0.5;              ///< a drift slope needs at least this much path, metres
  double path_step_m = 0.01;                ///< path length grows only in chords of at least this, metres (noise floor)
  /// Throws InputError naming the field and its bad value.
  void Validate() const;
};

/// The error at one sample, against the distance travelled along the reference.
struct ErrorSample {
  double t_s = 0.0;                ///< seconds
  double s_m = 0.0;                ///< path length along the reference (in path_step_m chords), metres
  double error_m = 0.0;            ///< position error |p_est - p_ref|, metres
  double heading_error_rad = 0.0;  ///< wrapped est - ref heading (0 without heading)
};

/// Errors over one segment length (KITTI devkit, ours with lab-sized lengths).
struct SegmentError {
  double length_m = 0.0;            ///< segment length, metres
  std::size_t count = 0;            ///< segments averaged (0: the path is shorter)
  double translation_pct = 0.0;     ///< mean |t_E| / L * 100
  double rotation_deg_per_m = 0.0;  ///< mean |theta_E| / L (0 without heading)
};

/// One figure for all segments: for kKitti the devkit's pooled mean over every segment (its
/// stats.txt), for kNavcal the mean of the per-length means over the lengths the path reaches.
struct SegmentsSummary {
  std::string definition;                    ///< "kitti" or "navcal"
  std::optional<double> translation_pct;     ///< mean |t_E| / L * 100
  std::optional<double> rotation_deg_per_m;  ///< mean |angle(R_E)| / L; nullopt without heading
  std::size_t count = 0;                     ///< segments pooled (kKitti) or lengths averaged (kNavcal)
  std::string note;                          ///< why a figure is missing
};

/// How far the robot goes before its error first exceeds a bound.
struct Reanchor {
  double threshold_m = 0.0;                    ///< the bound, metres
  std::optional<double> distance_m;            ///< path length at the first crossing; nullopt: never crossed
  std::optional<double> time_s;                ///< time since the first sample at the crossing
  std::optional<double> predicted_distance_m;  ///< threshold / drift slope (from the fitted line)
};

struct DriftResult {
  std::vector<ErrorSample> errors;   ///< one per paired sample
  double distance_m = 0.0;           ///< total reference path length, metres
  double duration_s = 0.0;           ///< seconds
  std::optional<double> rate;        ///< drift slope k = sum s e / sum s^2, metres per metre
  std::optional<double> rate_ci_lo;  ///< 95% interval, metres per metre: the block bootstrap widened by
  std::optional<double> rate_ci_hi;  ///< the alignment's and the time offset's standard errors (WidenRateInterval)
  std::optional<double> rate_bootstrap_ci_lo;  ///< the block-bootstrap interval alone, metres per metre
  std::optional<double> rate_bootstrap_ci_hi;
  std::optional<double> rate_alignment_std;    ///< standard error of the rate from the alignment fit (jackknife)
  std::optional<double> rate_offset_std;       ///< standard error of the rate from the time offset's
  std::optional<double> rate_calibration_std;  ///< standard error of the rate from the floor model's
  std::string rate_note;                       ///< why the rate is missing, if it is
  double max_error_m = 0.0;                    ///< metres
  double final_error_m = 0.0;                  ///< metres
  double rms_error_m = 0.0;                    ///< metres
  bool has_heading = false;
  std::optional<double> heading_rate_rad_per_m;  ///< signed slope of the heading error vs s
  double max_heading_error_rad = 0.0;
  double final_heading_error_rad = 0.0;
  std::vector<SegmentError> segments;
  SegmentsSummary segments_summary;
  std::vector<Reanchor> reanchor;
};

/// Widens the rate interval by an independent standard error `std` of the rate: each half-width
/// h becomes sqrt(h^2 + (1.96 std)^2). No-op without a rate or interval.
void WidenRateInterval(DriftResult& drift, double std);

/// Slope through the origin of e against s: k = sum s e / sum s^2 (0 when sum s^2 = 0).
double SlopeThroughOrigin(const std::vector<double>& s, const std::vector<double>& e);

/// 95% percentile interval of the slope through the origin by the circular block bootstrap:
/// `blocks` blocks of n / blocks consecutive samples (wrapping at the end) drawn with replacement (errors along a path
/// are correlated, so single samples must not be resampled independently).
std::pair<double, double> BootstrapSlopeInterval(const std::vector<double>& s, const std::vector<double>& e,
                                                 int replicates, int blocks, std::uint64_t seed);

/// Path length along noisy positions: the sum of chords of at least `step_m`, plus the distance
/// from the last chord end. Plain summation of 25 Hz camera noise of 1 mm adds about
/// 1 mm per sample, 1.5 m per minute on a standing robot; chords of 10 mm lose < 0.01% on curves.
std::vector<double> ChordPathLengths(const std::vector<Pose2>& path, double step_m);

/// Segment errors exactly as the KITTI odometry devkit (evaluate_odometry.cpp) defines them on
/// frame-paired 3-D poses (world_from_body): path length summed frame by frame along the
/// reference; a start every kKittiStepFrames frames; for each length L the first frame whose path
/// length exceeds the start's by more than L; E = (Xe_i^-1 Xe_j)^-1 (Xr_i^-1 Xr_j); translation
/// |t_E| / L, rotation acos((trace R_E - 1) / 2) / L; per-length means and, in `summary`, the
/// pooled mean over all segments. The devkit computes in float; this in double.
std::vector<SegmentError> KittiSegmentErrors(const std::vector<Eigen::Isometry3d>& reference,
                                             const std::vector<Eigen::Isometry3d>& estimate, SegmentsSummary& summary);

/// EvaluateDrift's `rate` alone (the same path chords, errors and slope through the origin), for
/// callers that remeasure it many times; nullopt, with `why`, below config.min_distance_m.
std::optional<double> DriftRate(const std::vector<Pose2>& reference, const std::vector<Pose2>& estimate,
                                const DriftConfig& config, std::string* why = nullptr);

/// All drift figures for sample-paired reference and (already aligned) estimate poses.
/// Headings are used only when `has_heading`.
DriftResult EvaluateDrift(const std::vector<double>& t_s, const std::vector<Pose2>& reference,
                          const std::vector<Pose2>& estimate, bool has_heading, const DriftConfig& config = {});

}  // namespace navcal::core
