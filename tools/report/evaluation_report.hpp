#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/evaluation/evaluation.hpp"
#include "tools/report/report_json.hpp"

namespace navcal::tools {

/// report.json `drift` (docs/design.md keys): the camera-measured drift of the estimate, report units.
struct DriftReport {
  double distance_m = 0.0;                                  ///< reference path length (chords), metres
  double duration_s = 0.0;                                  ///< seconds
  std::size_t samples = 0;                                  ///< paired samples
  std::optional<double> rate_mm_per_m;                      ///< slope through the origin of error vs distance
  std::optional<std::array<double, 2>> rate_ci95_mm_per_m;  ///< 95% interval [lo, hi]: bootstrap, alignment, offset
  std::optional<std::array<double, 2>> rate_ci95_bootstrap_mm_per_m;  ///< the block-bootstrap interval alone
  std::optional<double> rate_alignment_std_mm_per_m;    ///< the rate's standard error from the alignment fit
  std::optional<double> rate_offset_std_mm_per_m;       ///< the rate's standard error from the time offset
  std::optional<double> rate_calibration_std_mm_per_m;  ///< the rate's standard error from the floor model
  std::optional<double> max_error_mm;
  std::optional<double> final_error_mm;
  std::optional<double> rms_error_mm;
  std::optional<double> heading_rate_deg_per_m;
  std::optional<double> max_heading_error_deg;
  std::optional<double> final_heading_error_deg;
  double time_offset_s = 0.0;       ///< t_reference = t_estimate + offset, seconds
  std::optional<std::string> note;  ///< why a figure is null
};

/// `samples`: how many samples each side had and how many were paired.
struct SampleCounts {
  std::size_t reference = 0;
  std::size_t estimate = 0;
  std::size_t paired = 0;
  std::size_t duplicates_dropped = 0;  ///< input samples dropped for repeating the previous time stamp
};

/// `sync.clock`: the fitted robot clock.
struct ClockReport {
  double offset_s = 0.0;
  double skew_ppm = 0.0;
  double median_delay_ms = 0.0;
  double max_delay_ms = 0.0;
  std::size_t pairs = 0;
  std::size_t hull_points = 0;
};

/// `sync`: clock fit, latency and the offset the drift figures use.
struct SyncReport {
  std::optional<ClockReport> clock;
  std::optional<std::string> clock_note;
  std::optional<double> latency_s;
  std::optional<std::string> latency_signal;
  std::optional<double> latency_peak_correlation;
  std::optional<double> latency_std_s;  ///< standard error of latency_s from independent blocks
  bool latency_applied = false;         ///< false: not significant, not estimated, or none found
  double time_offset_s = 0.0;
  std::optional<std::string> note;
};

/// `plane`: the plane a pair of trajectory files is evaluated in (null for recordings).
struct PlaneReport {
  double out_of_plane_rms_mm = 0.0;
  std::array<double, 3> normal{0.0, 0.0, 1.0};  ///< unit, in the reference's frame
  std::optional<std::string> note;
  bool fitted = false;                     ///< false: both inputs planar in x-y
  double in_plane_extent_mm = 0.0;         ///< RMS in-plane distance from the centroid
  std::optional<double> scale;             ///< --align-scale: the estimate's fitted scale
  std::optional<double> alignment_rms_mm;  ///< residual of the 3-D whole-path alignment
};

/// `segments_summary`: one figure for all segments (KITTI: the devkit's pooled mean).
struct SegmentsSummaryReport {
  std::string definition;  ///< "navcal" or "kitti"
  std::optional<double> translation_pct;
  std::optional<double> rotation_deg_per_m;
  std::size_t count = 0;  ///< segments pooled (kitti) or lengths averaged (navcal)
  std::optional<std::string> note;
};

/// A planar pose in report units.
struct PoseReport {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double theta_deg = 0.0;
};

/// The quality of a fitted alignment (present with its floor_from_odom).
struct AlignmentFitReport {
  PoseReport floor_from_odom;
  std::size_t points = 0;
  double fit_span_s = 0.0;
  double rms_mm = 0.0;
};

/// `alignment`: how the estimate was placed on the floor; the fit's keys only when there is one.
struct AlignmentReport {
  std::string method;
  std::optional<AlignmentFitReport> fit;  ///< floor_from_odom, points, fit_span_s, rms_mm (null floor_from_odom: none)
  std::optional<double> whole_path_rms_mm;
  std::optional<PoseReport> whole_path_floor_from_odom;
  std::optional<std::string> note;
};

/// One `segments` row (KITTI style).
struct SegmentReport {
  double length_m = 0.0;
  std::size_t count = 0;
  std::optional<double> translation_pct;
  std::optional<double> rotation_deg_per_m;
  std::optional<std::string> note;
};

/// One `reanchor` row.
struct ReanchorReport {
  double threshold_mm = 0.0;
  std::optional<double> distance_m;
  std::optional<double> time_s;
  std::optional<double> predicted_distance_m;
  std::optional<std::string> note;
};

/// `odometry_calibration.nominal`: the parameters the robot used.
struct NominalOdometryReport {
  double left_radius_mm = 0.0;
  double right_radius_mm = 0.0;
  double track_mm = 0.0;
  double counts_per_rev = 0.0;
};

/// `odometry_calibration`: fitted parameters and the drift before and after.
struct OdometryCalibrationReport {
  NominalOdometryReport nominal;
  std::optional<double> left_radius_mm;
  std::optional<double> right_radius_mm;
  std::optional<double> track_mm;
  std::optional<double> left_radius_std_mm;
  std::optional<double> right_radius_std_mm;
  std::optional<double> track_std_mm;
  std::optional<double> e_d;
  std::optional<double> e_b;
  std::optional<std::size_t> intervals;
  std::optional<double> total_rotation_deg;
  std::optional<double> condition_number;
  std::optional<std::string> method;
  std::optional<double> marker_offset_x_mm;
  std::optional<double> marker_offset_y_mm;
  std::optional<double> marker_offset_x_std_mm;
  std::optional<double> marker_offset_y_std_mm;
  std::optional<double> position_rms_mm;
  std::optional<double> drift_before_mm_per_m;
  std::optional<double> drift_after_mm_per_m;
  std::optional<double> max_error_before_mm;
  std::optional<double> max_error_after_mm;
  std::optional<std::string> note;
};

/// One point of the gyro's Allan deviation.
struct AllanPointReport {
  double tau_s = 0.0;
  double adev_deg_s = 0.0;
};

/// `gyro`: bias, heading drift of the integrated gyro, noise figures.
struct GyroReport {
  std::optional<double> bias_deg_s;
  std::optional<std::string> bias_source;
  std::optional<double> heading_drift_deg_per_s;
  std::optional<double> heading_drift_deg_per_m;
  std::optional<double> final_heading_error_deg;
  std::optional<double> static_duration_s;
  std::optional<double> angle_random_walk_deg_per_sqrt_s;
  std::optional<double> bias_instability_deg_s;
  std::optional<double> bias_instability_tau_s;
  std::vector<AllanPointReport> allan;
  std::optional<std::string> note;
};

/// The evaluation part of report.json (docs/design.md keys): `drift`, `heading_source`, `samples`,
/// `sync`, `alignment`, `segments`, `reanchor`, `odometry_calibration`, `gyro`. Every figure in
/// report units (mm, deg, s); a figure the data cannot support is null and a `note` says why.
struct EvaluationReport {
  DriftReport drift;
  std::string heading_source;  ///< "reference" or "motion"
  SampleCounts samples;
  SyncReport sync;
  AlignmentReport alignment;
  std::vector<SegmentReport> segments;
  SegmentsSummaryReport segments_summary;
  std::optional<PlaneReport> plane;
  std::vector<ReanchorReport> reanchor;
  OdometryCalibrationReport odometry_calibration;
  GyroReport gyro;
};

/// The drift figures of one evaluation in report units (`time_offset_s` as the sync found it).
DriftReport MakeDriftReport(const core::DriftResult& drift, double time_offset_s);

/// The report of an evaluation made with `config`.
EvaluationReport MakeEvaluationReport(const core::EvaluationResult& result, const core::EvaluationConfig& config);

void to_json(nlohmann::json& j, const AlignmentReport& r);
void from_json(const nlohmann::json& j, AlignmentReport& r);
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(DriftReport, distance_m, duration_s, samples, rate_mm_per_m,
                                                rate_ci95_mm_per_m, max_error_mm, final_error_mm, rms_error_mm,
                                                heading_rate_deg_per_m, max_heading_error_deg, final_heading_error_deg,
                                                time_offset_s, note, rate_ci95_bootstrap_mm_per_m,
                                                rate_alignment_std_mm_per_m, rate_offset_std_mm_per_m,
                                                rate_calibration_std_mm_per_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SampleCounts, reference, estimate, paired, duplicates_dropped)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ClockReport, offset_s, skew_ppm, median_delay_ms, max_delay_ms, pairs,
                                                hull_points)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SyncReport, clock, clock_note, latency_s, latency_signal,
                                                latency_peak_correlation, latency_std_s, latency_applied, time_offset_s,
                                                note)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PlaneReport, out_of_plane_rms_mm, normal, note, fitted,
                                                in_plane_extent_mm, scale, alignment_rms_mm)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SegmentsSummaryReport, definition, translation_pct, rotation_deg_per_m,
                                                count, note)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PoseReport, x_mm, y_mm, theta_deg)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SegmentReport, length_m, count, translation_pct, rotation_deg_per_m,
                                                note)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ReanchorReport, threshold_mm, distance_m, time_s, predicted_distance_m,
                                                note)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(NominalOdometryReport, left_radius_mm, right_radius_mm, track_mm,
                                                counts_per_rev)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(OdometryCalibrationReport, nominal, left_radius_mm, right_radius_mm,
                                                track_mm, left_radius_std_mm, right_radius_std_mm, track_std_mm, e_d,
                                                e_b, intervals, total_rotation_deg, condition_number, method,
                                                marker_offset_x_mm, marker_offset_y_mm, marker_offset_x_std_mm,
                                                marker_offset_y_std_mm, position_rms_mm, drift_before_mm_per_m,
                                                drift_after_mm_per_m, max_error_before_mm, max_error_after_mm, note)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(AllanPointReport, tau_s, adev_deg_s)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GyroReport, bias_deg_s, bias_source, heading_drift_deg_per_s,
                                                heading_drift_deg_per_m, final_heading_error_deg, static_duration_s,
                                                angle_random_walk_deg_per_sqrt_s, bias_instability_deg_s,
                                                bias_instability_tau_s, allan, note)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(EvaluationReport, drift, heading_source, samples, sync, alignment,
                                                segments, segments_summary, plane, reanchor, odometry_calibration, gyro)

}  // namespace navcal::tools
