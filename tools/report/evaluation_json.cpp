#include "tools/report/evaluation_json.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "core/base/atomic_file.hpp"
#include "core/base/error.hpp"

namespace navcal::tools {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

nlohmann::json Or(const std::optional<double>& v, double scale = 1.0) {
  return v && std::isfinite(*v) ? nlohmann::json(*v * scale) : nlohmann::json(nullptr);
}
nlohmann::json Note(const std::string& text) { return text.empty() ? nlohmann::json(nullptr) : nlohmann::json(text); }

nlohmann::json DriftJson(const core::DriftResult& d, double time_offset_s) {
  nlohmann::json j;
  j["distance_m"] = d.distance_m;
  j["duration_s"] = d.duration_s;
  j["samples"] = d.errors.size();
  j["rate_mm_per_m"] = Or(d.rate, 1000.0);
  j["rate_ci95_mm_per_m"] = d.rate_ci_lo && d.rate_ci_hi
                                ? nlohmann::json::array({*d.rate_ci_lo * 1000.0, *d.rate_ci_hi * 1000.0})
                                : nlohmann::json(nullptr);
  j["max_error_mm"] = d.errors.empty() ? nlohmann::json(nullptr) : nlohmann::json(d.max_error_m * 1000.0);
  j["final_error_mm"] = d.errors.empty() ? nlohmann::json(nullptr) : nlohmann::json(d.final_error_m * 1000.0);
  j["rms_error_mm"] = d.errors.empty() ? nlohmann::json(nullptr) : nlohmann::json(d.rms_error_m * 1000.0);
  j["heading_rate_deg_per_m"] = Or(d.heading_rate_rad_per_m, kDeg);
  j["max_heading_error_deg"] = d.has_heading ? nlohmann::json(d.max_heading_error_rad * kDeg) : nlohmann::json(nullptr);
  j["final_heading_error_deg"] =
      d.has_heading ? nlohmann::json(d.final_heading_error_rad * kDeg) : nlohmann::json(nullptr);
  j["time_offset_s"] = time_offset_s;
  std::string note = d.rate_note;
  if (!d.has_heading && d.rate)
    note += std::string(note.empty() ? "" : "; ") + "no measured reference heading: heading figures null";
  j["note"] = Note(note);
  return j;
}

nlohmann::json PoseJson(const core::Pose2& p) {
  return {{"x_mm", p.x_m * 1000.0}, {"y_mm", p.y_m * 1000.0}, {"theta_deg", p.theta_rad * kDeg}};
}

}  // namespace

core::AlignmentMethod ParseAlignmentMethod(const std::string& text) {
  if (text == "initial") return core::AlignmentMethod::kInitialSegment;
  if (text == "known-start") return core::AlignmentMethod::kKnownStart;
  if (text == "whole") return core::AlignmentMethod::kWholePath;
  if (text == "none") return core::AlignmentMethod::kNone;
  throw core::InputError("--align: '" + text + "' is not one of initial, known-start, whole, none");
}

nlohmann::json EvaluationReportJson(const core::EvaluationResult& r, const core::EvaluationConfig& config) {
  nlohmann::json j;
  j["drift"] = DriftJson(r.drift, r.sync.time_offset_s);
  j["heading_source"] = r.heading_source;
  j["samples"] = {{"reference", r.reference_samples}, {"estimate", r.estimate_samples}, {"paired", r.paired_samples}};

  nlohmann::json sync;
  if (r.sync.clock) {
    const auto& c = *r.sync.clock;
    sync["clock"] = {{"offset_s", c.offset_s},
                     {"skew_ppm", c.skew * 1e6},
                     {"median_delay_ms", c.median_delay_s * 1000.0},
                     {"max_delay_ms", c.max_delay_s * 1000.0},
                     {"pairs", c.pairs},
                     {"hull_points", c.hull_points}};
  } else {
    sync["clock"] = nullptr;
  }
  sync["clock_note"] = Note(r.sync.clock_note);
  sync["latency_s"] = r.sync.latency ? nlohmann::json(r.sync.latency->lag_s) : nlohmann::json(nullptr);
  sync["latency_signal"] = Note(r.sync.latency_signal);
  sync["latency_peak_correlation"] =
      r.sync.latency ? nlohmann::json(r.sync.latency->peak_correlation) : nlohmann::json(nullptr);
  sync["time_offset_s"] = r.sync.time_offset_s;
  sync["note"] = Note(r.sync.latency_note);
  j["sync"] = sync;

  nlohmann::json align;
  align["method"] = core::AlignmentMethodName(config.alignment.method);
  if (r.alignment) {
    align["floor_from_odom"] = PoseJson(r.alignment->floor_from_odom);
    align["points"] = r.alignment->points;
    align["fit_span_s"] = r.alignment->fit_span_s;
    align["rms_mm"] = r.alignment->rms_m * 1000.0;
  } else {
    align["floor_from_odom"] = nullptr;
  }
  align["whole_path_rms_mm"] = r.whole_path ? nlohmann::json(r.whole_path->rms_m * 1000.0) : nlohmann::json(nullptr);
  align["whole_path_floor_from_odom"] =
      r.whole_path ? PoseJson(r.whole_path->floor_from_odom) : nlohmann::json(nullptr);
  align["note"] = Note(r.alignment_note);
  j["alignment"] = align;

  nlohmann::json segments = nlohmann::json::array();
  for (const auto& s : r.drift.segments) {
    const bool ok = s.count > 0;
    segments.push_back({{"length_m", s.length_m},
                        {"count", s.count},
                        {"translation_pct", ok ? nlohmann::json(s.translation_pct) : nlohmann::json(nullptr)},
                        {"rotation_deg_per_m",
                         ok && r.drift.has_heading ? nlohmann::json(s.rotation_deg_per_m) : nlohmann::json(nullptr)},
                        {"note", ok ? (r.drift.has_heading ? nlohmann::json(nullptr)
                                                           : nlohmann::json("no reference heading: the start "
                                                                            "rotation fitted to nearby positions"))
                                    : nlohmann::json("the path is shorter than the segment")}});
  }
  j["segments"] = segments;

  nlohmann::json reanchor = nlohmann::json::array();
  for (const auto& a : r.drift.reanchor) {
    reanchor.push_back(
        {{"threshold_mm", a.threshold_m * 1000.0},
         {"distance_m", Or(a.distance_m)},
         {"time_s", Or(a.time_s)},
         {"predicted_distance_m", Or(a.predicted_distance_m)},
         {"note", a.distance_m ? nlohmann::json(nullptr)
                               : nlohmann::json("not reached within " + std::to_string(r.drift.distance_m) + " m")}});
  }
  j["reanchor"] = reanchor;

  nlohmann::json odo;
  const auto& nominal = config.nominal_odometry;
  odo["nominal"] = {{"left_radius_mm", nominal.left_radius_m * 1000.0},
                    {"right_radius_mm", nominal.right_radius_m * 1000.0},
                    {"track_mm", nominal.track_m * 1000.0},
                    {"counts_per_rev", nominal.counts_per_rev}};
  const auto& cal = r.odometry.calibration.calibration;
  const auto mm = [&](double v) { return cal ? nlohmann::json(v * 1000.0) : nlohmann::json(nullptr); };
  odo["left_radius_mm"] = mm(cal ? cal->parameters.left_radius_m : 0.0);
  odo["right_radius_mm"] = mm(cal ? cal->parameters.right_radius_m : 0.0);
  odo["track_mm"] = mm(cal ? cal->parameters.track_m : 0.0);
  odo["left_radius_std_mm"] = mm(cal ? cal->left_radius_std_m : 0.0);
  odo["right_radius_std_mm"] = mm(cal ? cal->right_radius_std_m : 0.0);
  odo["track_std_mm"] = mm(cal ? cal->track_std_m : 0.0);
  odo["e_d"] = cal ? nlohmann::json(cal->e_d) : nlohmann::json(nullptr);
  odo["e_b"] = cal ? nlohmann::json(cal->e_b) : nlohmann::json(nullptr);
  odo["intervals"] = cal ? nlohmann::json(cal->intervals) : nlohmann::json(nullptr);
  odo["total_rotation_deg"] = cal ? nlohmann::json(cal->total_rotation_rad * kDeg) : nlohmann::json(nullptr);
  odo["condition_number"] = cal ? nlohmann::json(cal->condition_number) : nlohmann::json(nullptr);
  odo["method"] = cal ? nlohmann::json(cal->method) : nlohmann::json(nullptr);
  odo["marker_offset_x_mm"] = mm(cal ? cal->marker_offset_m.x() : 0.0);
  odo["marker_offset_y_mm"] = mm(cal ? cal->marker_offset_m.y() : 0.0);
  odo["marker_offset_x_std_mm"] = mm(cal ? cal->marker_offset_std_m.x() : 0.0);
  odo["marker_offset_y_std_mm"] = mm(cal ? cal->marker_offset_std_m.y() : 0.0);
  odo["position_rms_mm"] = cal && cal->method == "positions" ? mm(cal->position_rms_m) : nlohmann::json(nullptr);
  const auto rate = [](const std::optional<core::DriftResult>& d) {
    return d ? Or(d->rate, 1000.0) : nlohmann::json(nullptr);
  };
  const auto max_err = [](const std::optional<core::DriftResult>& d) {
    return d && !d->errors.empty() ? nlohmann::json(d->max_error_m * 1000.0) : nlohmann::json(nullptr);
  };
  odo["drift_before_mm_per_m"] = rate(r.odometry.before);
  odo["drift_after_mm_per_m"] = rate(r.odometry.after);
  odo["max_error_before_mm"] = max_err(r.odometry.before);
  odo["max_error_after_mm"] = max_err(r.odometry.after);
  std::string note = r.odometry.calibration.message;
  if (!r.odometry.note.empty()) note += (note.empty() ? "" : "; ") + r.odometry.note;
  odo["note"] = Note(note);
  j["odometry_calibration"] = odo;

  nlohmann::json gyro;
  const auto& g = r.gyro;
  gyro["bias_deg_s"] = Or(g.bias_rad_s, kDeg);
  gyro["bias_source"] = Note(g.bias_source);
  gyro["heading_drift_deg_per_s"] = Or(g.heading_drift_rad_per_s, kDeg);
  gyro["heading_drift_deg_per_m"] = Or(g.heading_drift_rad_per_m, kDeg);
  gyro["final_heading_error_deg"] = Or(g.final_heading_error_rad, kDeg);
  gyro["static_duration_s"] = Or(g.static_duration_s);
  gyro["angle_random_walk_deg_per_sqrt_s"] = Or(g.noise.angle_random_walk, kDeg);
  gyro["bias_instability_deg_s"] = Or(g.noise.bias_instability, kDeg);
  gyro["bias_instability_tau_s"] = Or(g.noise.bias_instability_tau_s);
  nlohmann::json allan = nlohmann::json::array();
  for (const auto& p : g.allan) allan.push_back({{"tau_s", p.tau_s}, {"adev_deg_s", p.adev * kDeg}});
  gyro["allan"] = allan;
  gyro["note"] = Note(g.note);
  j["gyro"] = gyro;
  return j;
}

std::string FormatErrorCsv(const core::EvaluationResult& r) {
  std::string out = "t_s,s_m,error_mm,heading_error_deg,x_ref_mm,y_ref_mm,x_est_mm,y_est_mm\n";
  char buf[256];
  const std::size_t n = std::min({r.drift.errors.size(), r.paired_reference.size(), r.paired_estimate.size()});
  for (std::size_t i = 0; i < n; ++i) {
    const auto& e = r.drift.errors[i];
    const auto& a = r.paired_reference[i];
    const auto& b = r.paired_estimate[i];
    std::snprintf(buf, sizeof buf, "%.6f,%.6f,%.4f,%.5f,%.4f,%.4f,%.4f,%.4f\n", e.t_s, e.s_m, e.error_m * 1000.0,
                  e.heading_error_rad * kDeg, a.x_m * 1000.0, a.y_m * 1000.0, b.x_m * 1000.0, b.y_m * 1000.0);
    out += buf;
  }
  return out;
}

void WriteEvaluationOutputs(const std::string& dir, const nlohmann::json& report,
                            const core::EvaluationResult& result) {
  const std::filesystem::path d(dir);
  core::WriteFileAtomic((d / "errors.csv").string(), FormatErrorCsv(result));
  core::WriteFileAtomic((d / "report.json").string(), report.dump(2) + "\n");
}

}  // namespace navcal::tools
