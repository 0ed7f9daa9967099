#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/evaluation/alignment.hpp"
#include "core/evaluation/allan.hpp"
#include "core/evaluation/clock_sync.hpp"
#include "core/evaluation/drift.hpp"
#include "core/evaluation/odometry_calibration.hpp"
#include "core/evaluation/trajectory.hpp"
#include "core/telemetry/telemetry_log.hpp"
#include "core/telemetry/telemetry_protocol.hpp"

namespace navcal::core {

/// One received telemetry sample with the host time it arrived (what the telemetry log reader gives).
using TelemetryRecord = TimedSample;

/// How the latency of the estimate behind the reference is found.
enum class LatencyMode {
  kDefault,  ///< 0 when both inputs share their time stamps (frame-synchronous, as KITTI), else kAuto
  kAuto,     ///< cross-correlated, applied only when significant
  kFixed,    ///< `latency_s` as given
};

/// Everything the evaluation can be told; the defaults are the report's.
struct EvaluationConfig {
  double reference_smoothing_s = 0.0;  ///< centred moving-average window on the camera track, seconds (0: none)
  double max_gap_s = 0.25;             ///< no interpolation across camera gaps longer than this, seconds
  LatencyMode latency_mode = LatencyMode::kDefault;
  double latency_s = 0.0;                ///< kFixed: estimate-minus-reference latency, seconds
  double latency_significance = 2.0;     ///< kAuto applies a lag only beyond this many standard errors
  bool allow_3d = false;                 ///< evaluate the in-plane part of motion that is not planar
  double max_out_of_plane_share = 0.05;  ///< planar: out-of-plane RMS at most this share of the in-plane extent
  double rate_half_window_s = 0.1;       ///< rates (heading rate, speed) by central differences over +-this
  LatencyConfig latency;
  AlignmentConfig alignment;
  DriftConfig drift;
  OdometryParameters nominal_odometry;  ///< what the robot's firmware assumes
  OdometryCalibrationConfig odometry_calibration;
  double motion_heading_min_speed_m_s = 0.02;  ///< single-marker tracks: heading from motion above this speed
  double min_static_s = 10.0;                  ///< a static segment for the Allan deviation must last this long
  /// Throws InputError naming the field and its bad value (and those of the nested configs).
  void Validate() const;
};

/// Clock offset/skew (telemetry only) and the remaining latency.
struct SyncResult {
  std::optional<ClockFit> clock;           ///< robot -> host clock (recordings)
  std::string clock_note;                  ///< why there is none
  std::optional<LatencyEstimate> latency;  ///< lag of the estimate behind the reference
  std::string latency_signal;              ///< "heading_rate", "gyro_rate" or "speed"
  std::optional<double> latency_std_s;     ///< standard error of `latency` from independent blocks, seconds
  bool latency_applied = false;            ///< false: estimated but not significant, or not estimated
  std::string latency_note;                ///< why it was not estimated or not applied
  double time_offset_s = 0.0;              ///< applied: t_reference = t_estimate + time_offset_s
};

/// The plane the evaluation works in (3-D inputs) and how the estimate was put into it.
struct PlaneResult {
  bool fitted = false;                                ///< false: both inputs were planar in x-y
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< in the reference's frame
  double out_of_plane_rms_m = 0.0;                    ///< reference positions from the plane, metres
  double in_plane_extent_m = 0.0;                     ///< RMS in-plane distance from the centroid, metres
  std::optional<double> scale;                        ///< fitted scale of the estimate (--align-scale)
  std::optional<double> alignment_rms_m;              ///< residual of the 3-D whole-path alignment, metres
  std::string note;
};

/// Gyro figures against the camera heading.
struct GyroResult {
  std::optional<double> bias_rad_s;               ///< mean gyro minus reference heading rate
  std::string bias_source;                        ///< "static_segment" or "reference_heading_rate"
  std::optional<double> heading_drift_rad_per_s;  ///< slope of the integrated-gyro heading error vs time
  std::optional<double> heading_drift_rad_per_m;  ///< the same error vs distance
  std::optional<double> final_heading_error_rad;
  std::optional<double> static_duration_s;  ///< longest segment without encoder motion, seconds
  std::vector<AllanPoint> allan;            ///< over that segment, if long enough
  GyroNoise noise;
  std::string note;
};

/// Odometry calibration and its effect on the drift.
struct OdometryReport {
  OdometryCalibrationOutcome calibration;
  std::optional<DriftResult> before;  ///< encoders re-integrated with the nominal parameters
  std::optional<DriftResult> after;   ///< with the fitted parameters (in-sample)
  std::string note;
};

/// Every figure of one evaluation. Optional fields are missing when the data cannot support
/// them; the matching note says why.
struct EvaluationResult {
  SyncResult sync;
  std::string heading_source;          ///< "reference" (two LEDs / mocap), "motion" or "none"
  std::optional<Alignment> alignment;  ///< the one the drift figures use
  std::string alignment_note;
  std::optional<Alignment> whole_path;  ///< diagnostic: the whole-path fit and its RMS
  DriftResult drift;
  std::size_t reference_samples = 0;
  std::size_t estimate_samples = 0;
  std::size_t paired_samples = 0;
  std::size_t duplicates_dropped = 0;   ///< samples dropped from the inputs for a repeated time stamp
  PlaneResult plane;                    ///< trajectory pairs
  OdometryReport odometry;              ///< recordings only
  GyroResult gyro;                      ///< recordings only
  std::vector<double> paired_t_s;       ///< reference times of the paired samples (host clock)
  std::vector<Pose2> paired_reference;  ///< reference at those times, floor frame
  std::vector<Pose2> paired_estimate;   ///< aligned estimate at those times, floor frame
};

/// Camera track (host seconds, floor metres, optional heading) against a robot's telemetry:
/// clock fit, latency, association by interpolation, alignment, drift, odometry calibration,
/// gyro. Throws InputError when there is nothing to compare (no overlap in time).
EvaluationResult EvaluateRecording(const Trajectory& reference, const std::vector<TelemetryRecord>& telemetry,
                                   const EvaluationConfig& config = {});

/// The drift slope of `base`'s estimate (its aligned paired poses) against another reference
/// track, with base's time sync kept and the alignment and slope redone as in the evaluation (no
/// bootstrap): how the figure moves when the reference's error changes (a draw of the floor
/// model's error). nullopt when it cannot be measured.
std::optional<double> RemeasureDriftRate(const EvaluationResult& base, const Trajectory& reference,
                                         const EvaluationConfig& config);

/// Adds an independent standard error of the drift rate from the reference's calibration to
/// `result` (drift.rate_calibration_std) and widens the drift interval by it.
void AddCalibrationUncertainty(EvaluationResult& result, double rate_std);

/// A planar ground truth against a planar estimate: latency, interpolation, alignment, drift.
/// The estimate's times are on the truth's clock up to the latency.
EvaluationResult EvaluateTrajectories(const Trajectory& reference, const Trajectory& estimate,
                                      const EvaluationConfig& config = {});

/// Trajectory files of any dimension: inputs both planar in x-y are evaluated as they are;
/// otherwise the reference's plane of motion is fitted (refused, InputError naming the
/// reference's file, when its out-of-plane RMS exceeds max_out_of_plane_share of its in-plane
/// extent, unless allow_3d), the estimate is aligned to the reference in 3-D (whole path, rigid
/// or with scale), and both are evaluated in that plane; KITTI segments use the 3-D poses.
EvaluationResult EvaluateTrajectories(const PoseTrack& reference, const PoseTrack& estimate,
                                      const EvaluationConfig& config = {});

}  // namespace navcal::core
