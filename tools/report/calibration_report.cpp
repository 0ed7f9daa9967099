#include "tools/report/calibration_report.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace navcal::tools {

ModelFitReport MakeModelFitReport(const core::ModelFit& fit) {
  ModelFitReport row;
  const bool poly = fit.kind == core::FloorModelKind::kPolynomial;
  row.model = poly ? "poly" : fit.kind == core::FloorModelKind::kRadial ? "radial" : "blend";
  row.name = fit.model.Name();
  for (std::size_t k = 0; k < fit.model.parts.size(); ++k)
    row.blend.emplace_back(fit.model.parts[k].Name(), fit.model.weights[k]);
  if (poly) row.order = fit.order;
  row.n_coeffs = fit.n_coeffs;
  row.supported = fit.supported;
  row.ill_conditioned = fit.ill_conditioned;
  row.rank = fit.rank;
  if (fit.supported) {
    row.fit_rms_mm = Finite(fit.fit_rms_m, 1000.0);
    row.loo_rms_mm = Finite(fit.loo_rms_m, 1000.0);
    if (fit.interior_loo_rms_m > 0.0) row.interior_loo_rms_mm = Finite(fit.interior_loo_rms_m, 1000.0);
  }
  if (fit.condition_number > 0) row.condition_number = Finite(fit.condition_number);
  if (fit.supported) row.hull_leverage = Finite(fit.hull_leverage);
  row.note = NoteOrNull(fit.note);
  return row;
}

CalibrationReport MakeCalibrationReport(const core::FloorCalibrationResult& result,
                                        const std::vector<core::ReferencePoint>& points) {
  CalibrationReport r;
  r.chosen = MakeModelFitReport(result.chosen);
  r.chosen_order = r.chosen.order;
  r.chosen_model = r.chosen.model;
  for (const auto& f : result.orders) r.orders.push_back(MakeModelFitReport(f));
  if (result.radial) r.radial = MakeModelFitReport(*result.radial);
  for (const auto& f : result.lens_models) r.lens_models.push_back(MakeModelFitReport(f));
  r.best_model = result.best_model;
  r.model_errors = result.model_error_ids;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    r.points.push_back({p.id, p.pixel_in_image.x(), p.pixel_in_image.y(), 1000.0 * p.point_in_floor_m.x(),
                        1000.0 * p.point_in_floor_m.y(), Finite(result.chosen.residuals_m[i].norm(), 1000.0),
                        Finite(result.chosen.loo_residuals_m[i].norm(), 1000.0), static_cast<bool>(result.outlier[i]),
                        i < result.interior.size() && result.interior[i]});
  }
  r.outliers = result.outlier_ids;
  r.blend_judged_inside = result.blend_judged_inside;
  return r;
}

void to_json(nlohmann::json& j, const ModelFitReport& r) {
  j = {{"model", r.model},
       {"name", r.name},
       {"order", r.order},
       {"n_coeffs", r.n_coeffs},
       {"supported", r.supported},
       {"ill_conditioned", r.ill_conditioned},
       {"rank", r.rank},
       {"fit_rms_mm", r.fit_rms_mm},
       {"loo_rms_mm", r.loo_rms_mm},
       {"interior_loo_rms_mm", r.interior_loo_rms_mm},
       {"condition_number", r.condition_number},
       {"hull_leverage", r.hull_leverage},
       {"note", r.note}};
  if (!r.blend.empty()) {
    nlohmann::json parts = nlohmann::json::array();
    for (const auto& [name, weight] : r.blend) parts.push_back({{"name", name}, {"weight", weight}});
    j["blend"] = parts;
  }
  if (r.control) {
    j["control_rms_mm"] = r.control->control_rms_mm;
    j["control_rms_truth_mm"] = r.control->control_rms_truth_mm;
  }
  if (r.paper_control_rms_mm) j["paper_control_rms_mm"] = *r.paper_control_rms_mm;
}

void from_json(const nlohmann::json& j, ModelFitReport& r) {
  r = ModelFitReport{};
  r.model = j.value("model", r.model);
  r.name = j.value("name", r.name);
  r.order = j.value("order", r.order);
  r.n_coeffs = j.value("n_coeffs", 0);
  r.supported = j.value("supported", false);
  r.ill_conditioned = j.value("ill_conditioned", false);
  r.rank = j.value("rank", 0);
  r.fit_rms_mm = j.value("fit_rms_mm", r.fit_rms_mm);
  r.loo_rms_mm = j.value("loo_rms_mm", r.loo_rms_mm);
  r.interior_loo_rms_mm = j.value("interior_loo_rms_mm", r.interior_loo_rms_mm);
  r.condition_number = j.value("condition_number", r.condition_number);
  r.hull_leverage = j.value("hull_leverage", r.hull_leverage);
  r.note = j.value("note", r.note);
  if (j.contains("control_rms_mm") || j.contains("control_rms_truth_mm"))
    r.control = ControlFigures{j.value("control_rms_mm", std::optional<double>()),
                               j.value("control_rms_truth_mm", std::optional<double>())};
  r.paper_control_rms_mm = j.value("paper_control_rms_mm", r.paper_control_rms_mm);
  if (j.contains("blend") && j["blend"].is_array())
    for (const auto& part : j["blend"]) r.blend.emplace_back(part.value("name", ""), part.value("weight", 0.0));
}

void to_json(nlohmann::json& j, const CalibrationReport& r) {
  j = {{"chosen_order", r.chosen_order},
       {"chosen_model", r.chosen_model},
       {"chosen", r.chosen},
       {"orders", r.orders},
       {"radial", r.radial},
       {"lens_models", r.lens_models},
       {"best_model", r.best_model},
       {"points", r.points},
       {"outliers", r.outliers},
       {"model_errors", r.model_errors},
       {"blend_judged_inside", r.blend_judged_inside}};
  if (r.procedure) {
    j["reference_points"] = r.procedure->reference_points;
    j["control_points"] = r.procedure->control_points;
    j["missing_points"] = r.procedure->missing_points;
    j["detection"] = r.procedure->detection;
  }
}

void from_json(const nlohmann::json& j, CalibrationReport& r) {
  r = CalibrationReport{};
  r.chosen_order = j.value("chosen_order", r.chosen_order);
  r.chosen_model = j.value("chosen_model", r.chosen_model);
  r.chosen = j.value("chosen", r.chosen);
  r.orders = j.value("orders", r.orders);
  r.radial = j.value("radial", r.radial);
  r.lens_models = j.value("lens_models", r.lens_models);
  r.best_model = j.value("best_model", r.best_model);
  r.model_errors = j.value("model_errors", r.model_errors);
  r.blend_judged_inside = j.value("blend_judged_inside", false);
  r.points = j.value("points", r.points);
  r.outliers = j.value("outliers", r.outliers);
  if (j.contains("reference_points")) {
    CalibrationProcedureReport p;
    p.reference_points = j.value("reference_points", std::size_t{0});
    p.control_points = j.value("control_points", std::size_t{0});
    p.missing_points = j.value("missing_points", p.missing_points);
    p.detection = j.value("detection", p.detection);
    r.procedure = p;
  }
}

std::string CalibrationText(const core::FloorCalibrationResult& result,
                            const std::vector<core::ReferencePoint>& points) {
  std::string out = fmt::format("{} reference points, {} inliers\n\n", points.size(), result.inliers);
  out += fmt::format("{:<13} {:>6} {:>12} {:>12} {:>13} {:>12}  {}\n", "model", "coeffs", "fit_rms_mm", "loo_rms_mm",
                     "loo_inside_mm", "condition", "note");
  auto row = [&](const core::ModelFit& f) {
    const std::string name =
        f.kind == core::FloorModelKind::kPolynomial ? fmt::format("order {}", f.order) : f.model.Name();
    if (!f.supported)
      return fmt::format("{:<13} {:>6} {:>12} {:>12} {:>13} {:>12}  {}\n", name, f.n_coeffs, "-", "-", "-", "-",
                         f.note);
    const std::string inside = f.interior_loo_rms_m > 0.0 ? fmt::format("{:.3f}", 1000 * f.interior_loo_rms_m) : "-";
    return fmt::format("{:<13} {:>6} {:>12.3f} {:>12.3f} {:>13} {:>12.3g}  {}\n", name, f.n_coeffs, 1000 * f.fit_rms_m,
                       1000 * f.loo_rms_m, inside, f.condition_number, f.note);
  };
  for (const auto& f : result.orders) out += row(f);
  if (result.radial) out += row(*result.radial);
  for (const auto& f : result.lens_models) out += row(f);
  out += fmt::format("\nchosen: {} (leave-one-out RMS {:.3f} mm)\n", result.chosen.model.Name(),
                     1000 * result.chosen.loo_rms_m);
  if (result.blend_judged_inside) {
    const auto inside = std::count(result.interior.begin(), result.interior.end(), true);
    out += fmt::format("model auto's blend was judged by the {} points inside the hull of the others (loo_inside_mm)\n",
                       inside);
  }
  const core::FloorModel& m = result.chosen.model;
  if (m.kind == core::FloorModelKind::kPolynomial) {
    const auto names = core::PolynomialTermNames(m.polynomial.order);
    out += "coefficients (normalised pixel coordinates -> mm):\n";
    for (std::size_t k = 0; k < names.size(); ++k) {
      out += fmt::format("  {:<10} x' {:>14.6f}   y' {:>14.6f}\n", names[k],
                         1000 * m.polynomial.coefficients(static_cast<Eigen::Index>(k), 0),
                         1000 * m.polynomial.coefficients(static_cast<Eigen::Index>(k), 1));
    }
  } else if (m.kind == core::FloorModelKind::kRadial) {
    out += fmt::format("k1 {:.6f}  k2 {:.6f}  centre ({:.2f}, {:.2f}) px\n", m.radial.k1, m.radial.k2,
                       m.radial.centre_px.x(), m.radial.centre_px.y());
  } else {
    out += "a blend of the models (weights from their leave-one-out residuals):";
    for (std::size_t k = 0; k < m.parts.size(); ++k) out += fmt::format(" {} {:.3f}", m.parts[k].Name(), m.weights[k]);
    out += "\n";
  }
  out += fmt::format("\n{:<8} {:>9} {:>9} {:>10} {:>10} {:>12} {:>12}\n", "id", "px", "py", "x_mm", "y_mm",
                     "residual_mm", "loo_mm");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    out += fmt::format("{:<8} {:>9.2f} {:>9.2f} {:>10.1f} {:>10.1f} {:>12.3f} {:>12.3f}{}\n", p.id,
                       p.pixel_in_image.x(), p.pixel_in_image.y(), 1000 * p.point_in_floor_m.x(),
                       1000 * p.point_in_floor_m.y(), 1000 * result.chosen.residuals_m[i].norm(),
                       1000 * result.chosen.loo_residuals_m[i].norm(), result.outlier[i] ? "  OUTLIER (excluded)" : "");
  }
  return out;
}

}  // namespace navcal::tools
