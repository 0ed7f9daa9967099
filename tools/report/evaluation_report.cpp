#include "tools/report/evaluation_report.hpp"

#include "core/base/angles.hpp"

namespace navcal::tools {
namespace {

PoseReport MakePoseReport(const core::Pose2& p) {
  return {p.x_m * 1000.0, p.y_m * 1000.0, p.theta_rad * core::kDegPerRad};
}

std::optional<double> RateMmPerM(const std::optional<core::DriftResult>& d) {
  return d ? Finite(d->rate, 1000.0) : std::nullopt;
}
std::optional<double> MaxErrorMm(const std::optional<core::DriftResult>& d) {
  return d && !d->errors.empty() ? Finite(d->max_error_m, 1000.0) : std::nullopt;
}

SyncReport MakeSyncReport(const core::SyncResult& s) {
  SyncReport r;
  if (s.clock) {
    const auto& c = *s.clock;
    r.clock = ClockReport{c.offset_s, c.skew * 1e6, c.median_delay_s * 1000.0, c.max_delay_s * 1000.0,
                          c.pairs,    c.hull_points};
  }
  r.clock_note = NoteOrNull(s.clock_note);
  if (s.latency) {
    r.latency_s = Finite(s.latency->lag_s);
    r.latency_peak_correlation = Finite(s.latency->peak_correlation);
  }
  r.latency_std_s = Finite(s.latency_std_s);
  r.latency_applied = s.latency_applied;
  r.latency_signal = NoteOrNull(s.latency_signal);
  r.time_offset_s = s.time_offset_s;
  r.note = NoteOrNull(s.latency_note);
  return r;
}

AlignmentReport MakeAlignmentReport(const core::EvaluationResult& e, const core::EvaluationConfig& config) {
  AlignmentReport r;
  r.method = core::AlignmentMethodName(config.alignment.method);
  if (e.alignment)
    r.fit = AlignmentFitReport{MakePoseReport(e.alignment->floor_from_odom), e.alignment->points,
                               e.alignment->fit_span_s, e.alignment->rms_m * 1000.0};
  if (e.whole_path) {
    r.whole_path_rms_mm = Finite(e.whole_path->rms_m, 1000.0);
    r.whole_path_floor_from_odom = MakePoseReport(e.whole_path->floor_from_odom);
  }
  r.note = NoteOrNull(e.alignment_note);
  return r;
}

OdometryCalibrationReport MakeOdometryReport(const core::EvaluationResult& e, const core::EvaluationConfig& config) {
  OdometryCalibrationReport r;
  const auto& nominal = config.nominal_odometry;
  r.nominal = {nominal.left_radius_m * 1000.0, nominal.right_radius_m * 1000.0, nominal.track_m * 1000.0,
               nominal.counts_per_rev};
  if (const auto& cal = e.odometry.calibration.calibration) {
    r.left_radius_mm = Finite(cal->parameters.left_radius_m, 1000.0);
    r.right_radius_mm = Finite(cal->parameters.right_radius_m, 1000.0);
    r.track_mm = Finite(cal->parameters.track_m, 1000.0);
    r.left_radius_std_mm = Finite(cal->left_radius_std_m, 1000.0);
    r.right_radius_std_mm = Finite(cal->right_radius_std_m, 1000.0);
    r.track_std_mm = Finite(cal->track_std_m, 1000.0);
    r.e_d = Finite(cal->e_d);
    r.e_b = Finite(cal->e_b);
    r.intervals = cal->intervals;
    r.total_rotation_deg = Finite(cal->total_rotation_rad, core::kDegPerRad);
    r.condition_number = Finite(cal->condition_number);
    r.method = cal->method;
    r.marker_offset_x_mm = Finite(cal->marker_offset_m.x(), 1000.0);
    r.marker_offset_y_mm = Finite(cal->marker_offset_m.y(), 1000.0);
    r.marker_offset_x_std_mm = Finite(cal->marker_offset_std_m.x(), 1000.0);
    r.marker_offset_y_std_mm = Finite(cal->marker_offset_std_m.y(), 1000.0);
    if (cal->method == "positions") r.position_rms_mm = Finite(cal->position_rms_m, 1000.0);
  }
  r.drift_before_mm_per_m = RateMmPerM(e.odometry.before);
  r.drift_after_mm_per_m = RateMmPerM(e.odometry.after);
  r.max_error_before_mm = MaxErrorMm(e.odometry.before);
  r.max_error_after_mm = MaxErrorMm(e.odometry.after);
  std::string note = e.odometry.calibration.message;
  if (!e.odometry.note.empty()) note += (note.empty() ? "" : "; ") + e.odometry.note;
  r.note = NoteOrNull(note);
  return r;
}

GyroReport MakeGyroReport(const core::GyroResult& g) {
  GyroReport r;
  r.bias_deg_s = Finite(g.bias_rad_s, core::kDegPerRad);
  r.bias_source = NoteOrNull(g.bias_source);
  r.heading_drift_deg_per_s = Finite(g.heading_drift_rad_per_s, core::kDegPerRad);
  r.heading_drift_deg_per_m = Finite(g.heading_drift_rad_per_m, core::kDegPerRad);
  r.final_heading_error_deg = Finite(g.final_heading_error_rad, core::kDegPerRad);
  r.static_duration_s = Finite(g.static_duration_s);
  r.angle_random_walk_deg_per_sqrt_s = Finite(g.noise.angle_random_walk, core::kDegPerRad);
  r.bias_instability_deg_s = Finite(g.noise.bias_instability, core::kDegPerRad);
  r.bias_instability_tau_s = Finite(g.noise.bias_instability_tau_s);
  for (const auto& p : g.allan) r.allan.push_back({p.tau_s, p.adev * core::kDegPerRad});
  r.note = NoteOrNull(g.note);
  return r;
}

}  // namespace

DriftReport MakeDriftReport(const core::DriftResult& d, double time_offset_s) {
  DriftReport r;
  r.distance_m = d.distance_m;
  r.duration_s = d.duration_s;
  r.samples = d.errors.size();
  r.rate_mm_per_m = Finite(d.rate, 1000.0);
  if (d.rate_ci_lo && d.rate_ci_hi) r.rate_ci95_mm_per_m = std::array{*d.rate_ci_lo * 1000.0, *d.rate_ci_hi * 1000.0};
  if (d.rate_bootstrap_ci_lo && d.rate_bootstrap_ci_hi)
    r.rate_ci95_bootstrap_mm_per_m = std::array{*d.rate_bootstrap_ci_lo * 1000.0, *d.rate_bootstrap_ci_hi * 1000.0};
  r.rate_alignment_std_mm_per_m = Finite(d.rate_alignment_std, 1000.0);
  r.rate_offset_std_mm_per_m = Finite(d.rate_offset_std, 1000.0);
  r.rate_calibration_std_mm_per_m = Finite(d.rate_calibration_std, 1000.0);
  if (!d.errors.empty()) {
    r.max_error_mm = Finite(d.max_error_m, 1000.0);
    r.final_error_mm = Finite(d.final_error_m, 1000.0);
    r.rms_error_mm = Finite(d.rms_error_m, 1000.0);
  }
  r.heading_rate_deg_per_m = Finite(d.heading_rate_rad_per_m, core::kDegPerRad);
  if (d.has_heading) {
    r.max_heading_error_deg = Finite(d.max_heading_error_rad, core::kDegPerRad);
    r.final_heading_error_deg = Finite(d.final_heading_error_rad, core::kDegPerRad);
  }
  r.time_offset_s = time_offset_s;
  std::string note = d.rate_note;
  if (!d.has_heading && d.rate)
    note += std::string(note.empty() ? "" : "; ") + "no measured reference heading: heading figures null";
  r.note = NoteOrNull(note);
  return r;
}

EvaluationReport MakeEvaluationReport(const core::EvaluationResult& e, const core::EvaluationConfig& config) {
  EvaluationReport r;
  r.drift = MakeDriftReport(e.drift, e.sync.time_offset_s);
  r.heading_source = e.heading_source;
  r.samples = {e.reference_samples, e.estimate_samples, e.paired_samples, e.duplicates_dropped};
  r.sync = MakeSyncReport(e.sync);
  r.alignment = MakeAlignmentReport(e, config);
  for (const auto& s : e.drift.segments) {
    SegmentReport row{s.length_m, s.count, std::nullopt, std::nullopt, std::nullopt};
    if (s.count > 0) {
      row.translation_pct = Finite(s.translation_pct);
      if (e.drift.has_heading)
        row.rotation_deg_per_m = Finite(s.rotation_deg_per_m);
      else
        row.note = "no reference heading: the start rotation fitted to nearby positions";
    } else {
      row.note = "the path is shorter than the segment";
    }
    r.segments.push_back(row);
  }
  const auto& summary = e.drift.segments_summary;
  r.segments_summary = {summary.definition, Finite(summary.translation_pct), Finite(summary.rotation_deg_per_m),
                        summary.count, NoteOrNull(summary.note)};
  if (!e.plane.note.empty()) {
    const auto& p = e.plane;
    r.plane = PlaneReport{p.out_of_plane_rms_m * 1000.0,
                          {p.normal.x(), p.normal.y(), p.normal.z()},
                          p.note,
                          p.fitted,
                          p.in_plane_extent_m * 1000.0,
                          Finite(p.scale),
                          Finite(p.alignment_rms_m, 1000.0)};
  }
  for (const auto& a : e.drift.reanchor) {
    r.reanchor.push_back(
        {a.threshold_m * 1000.0, Finite(a.distance_m), Finite(a.time_s), Finite(a.predicted_distance_m),
         a.distance_m ? std::nullopt
                      : std::optional<std::string>("not reached within " + std::to_string(e.drift.distance_m) + " m")});
  }
  r.odometry_calibration = MakeOdometryReport(e, config);
  r.gyro = MakeGyroReport(e.gyro);
  return r;
}

void to_json(nlohmann::json& j, const AlignmentReport& r) {
  j = {{"method", r.method},
       {"whole_path_rms_mm", r.whole_path_rms_mm},
       {"whole_path_floor_from_odom", r.whole_path_floor_from_odom},
       {"note", r.note}};
  j["floor_from_odom"] = nullptr;
  if (r.fit) {
    j["floor_from_odom"] = r.fit->floor_from_odom;
    j["points"] = r.fit->points;
    j["fit_span_s"] = r.fit->fit_span_s;
    j["rms_mm"] = r.fit->rms_mm;
  }
}

void from_json(const nlohmann::json& j, AlignmentReport& r) {
  r = AlignmentReport{};
  r.method = j.value("method", r.method);
  if (j.contains("floor_from_odom") && j["floor_from_odom"].is_object())
    r.fit = AlignmentFitReport{j["floor_from_odom"].get<PoseReport>(), j.value("points", std::size_t{0}),
                               j.value("fit_span_s", 0.0), j.value("rms_mm", 0.0)};
  r.whole_path_rms_mm = j.value("whole_path_rms_mm", r.whole_path_rms_mm);
  r.whole_path_floor_from_odom = j.value("whole_path_floor_from_odom", r.whole_path_floor_from_odom);
  r.note = j.value("note", r.note);
}

}  // namespace navcal::tools
