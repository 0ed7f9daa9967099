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

/// Everything the evaluation can be told; the defaults are the report's.
struct EvaluationConfig {
  double reference_smoothing_s = 0.0;  ///< centred moving-average window on the camera track, seconds (0: none)
  double max_gap_s = 0.25;             ///< no interpolation across camera gaps longer than this, seconds
  bool estimate_latency = true;        ///< cross-correlate; otherwise apply `latency_s`
  double latency_s = 0.0;              ///< telemetry-minus-camera latency when not estimated, seconds
  double rate_half_window_s = 0.1;     ///< rates (heading rate, speed) by central differences over +-this
  LatencyConfig latency;
  AlignmentConfig alignment;
  DriftConfig drift;
  OdometryParameters nominal_odometry;  ///< what the robot's firmware assumes
  OdometryCalibrationConfig odometry_calibration;
  double motion_heading_min_speed_m_s = 0.02;  ///< single-marker tracks: heading from motion above this speed
  double min_static_s = 10.0;                  ///< a static segment for the Allan deviation must last this long
};

/// Clock offset/skew (telemetry only) and the remaining latency.
struct SyncResult {
  std::optional<ClockFit> clock;           ///< robot -> host clock (recordings)
  std::string clock_note;                  ///< why there is none
  std::optional<LatencyEstimate> latency;  ///< lag of the estimate behind the reference
  std::string latency_signal;              ///< "heading_rate", "gyro_rate" or "speed"
  std::string latency_note;                ///< why it was not estimated
  double time_offset_s = 0.0;              ///< applied: t_reference = t_estimate + time_offset_s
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

/// A ground truth against any estimate (TUM or CSV files): latency, interpolation, alignment,
/// drift. The estimate's times are on the truth's clock up to the estimated offset.
EvaluationResult EvaluateTrajectories(const Trajectory& reference, const Trajectory& estimate,
                                      const EvaluationConfig& config = {});

}  // namespace navcal::core
