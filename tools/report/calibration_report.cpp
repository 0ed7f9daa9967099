#include "tools/report/calibration_report.hpp"

#include <cmath>

#include <fmt/format.h>

namespace navcal::tools {
namespace {

nlohmann::json Millimetres(double metres) {
  return std::isfinite(metres) ? nlohmann::json(1000.0 * metres) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json ModelFitJson(const core::ModelFit& fit) {
  nlohmann::json row;
  row["model"] = fit.kind == core::FloorModelKind::kPolynomial ? "poly" : "radial";
  row["order"] = fit.kind == core::FloorModelKind::kPolynomial ? nlohmann::json(fit.order) : nlohmann::json(nullptr);
  row["n_coeffs"] = fit.n_coeffs;
  row["supported"] = fit.supported;
  row["ill_conditioned"] = fit.ill_conditioned;
  row["rank"] = fit.rank;
  row["fit_rms_mm"] = fit.supported ? Millimetres(fit.fit_rms_m) : nullptr;
  row["loo_rms_mm"] = fit.supported ? Millimetres(fit.loo_rms_m) : nullptr;
  row["condition_number"] = std::isfinite(fit.condition_number) && fit.condition_number > 0
                                ? nlohmann::json(fit.condition_number)
                                : nlohmann::json(nullptr);
  row["note"] = fit.note.empty() ? nlohmann::json(nullptr) : nlohmann::json(fit.note);
  return row;
}

nlohmann::json CalibrationJson(const core::FloorCalibrationResult& result,
                               const std::vector<core::ReferencePoint>& points) {
  nlohmann::json j;
  const bool poly = result.chosen.kind == core::FloorModelKind::kPolynomial;
  j["chosen_order"] = poly ? nlohmann::json(result.chosen.order) : nlohmann::json(nullptr);
  j["chosen_model"] = poly ? "poly" : "radial";
  j["chosen"] = ModelFitJson(result.chosen);
  j["orders"] = nlohmann::json::array();
  for (const auto& f : result.orders) j["orders"].push_back(ModelFitJson(f));
  j["radial"] = result.radial ? ModelFitJson(*result.radial) : nlohmann::json(nullptr);
  j["points"] = nlohmann::json::array();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    j["points"].push_back({{"id", p.id},
                           {"px", p.pixel_in_image.x()},
                           {"py", p.pixel_in_image.y()},
                           {"x_mm", 1000.0 * p.point_in_floor_m.x()},
                           {"y_mm", 1000.0 * p.point_in_floor_m.y()},
                           {"residual_mm", Millimetres(result.chosen.residuals_m[i].norm())},
                           {"loo_residual_mm", Millimetres(result.chosen.loo_residuals_m[i].norm())},
                           {"outlier", static_cast<bool>(result.outlier[i])}});
  }
  j["outliers"] = result.outlier_ids;
  return j;
}

std::string CalibrationText(const core::FloorCalibrationResult& result,
                            const std::vector<core::ReferencePoint>& points) {
  std::string out = fmt::format("{} reference points, {} inliers\n\n", points.size(), result.inliers);
  out += fmt::format("{:<8} {:>6} {:>12} {:>12} {:>12}  {}\n", "model", "coeffs", "fit_rms_mm", "loo_rms_mm",
                     "condition", "note");
  auto row = [&](const core::ModelFit& f) {
    const std::string name = f.kind == core::FloorModelKind::kPolynomial ? fmt::format("order {}", f.order) : "radial";
    if (!f.supported)
      return fmt::format("{:<8} {:>6} {:>12} {:>12} {:>12}  {}\n", name, f.n_coeffs, "-", "-", "-", f.note);
    return fmt::format("{:<8} {:>6} {:>12.3f} {:>12.3f} {:>12.3g}  {}\n", name, f.n_coeffs, 1000 * f.fit_rms_m,
                       1000 * f.loo_rms_m, f.condition_number, f.note);
  };
  for (const auto& f : result.orders) out += row(f);
  if (result.radial) out += row(*result.radial);
  out += fmt::format("\nchosen: {} (leave-one-out RMS {:.3f} mm)\n", result.chosen.model.Name(),
                     1000 * result.chosen.loo_rms_m);
  const core::FloorModel& m = result.chosen.model;
  if (m.kind == core::FloorModelKind::kPolynomial) {
    const auto names = core::PolynomialTermNames(m.polynomial.order);
    out += "coefficients (normalised pixel coordinates -> mm):\n";
    for (std::size_t k = 0; k < names.size(); ++k) {
      out += fmt::format("  {:<10} x' {:>14.6f}   y' {:>14.6f}\n", names[k],
                         1000 * m.polynomial.coefficients(static_cast<Eigen::Index>(k), 0),
                         1000 * m.polynomial.coefficients(static_cast<Eigen::Index>(k), 1));
    }
  } else {
    out += fmt::format("k1 {:.6f}  k2 {:.6f}  centre ({:.2f}, {:.2f}) px\n", m.radial.k1, m.radial.k2,
                       m.radial.centre_px.x(), m.radial.centre_px.y());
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
