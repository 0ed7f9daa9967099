#include "core/calibration/floor_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "core/base/error.hpp"
#include "core/calibration/floor_model_draws.hpp"
#include "core/calibration/model_stacking.hpp"

namespace navcal::core {
namespace {

constexpr double kRankTolerance = 1e-9;  // relative singular value below which a direction is absent
constexpr double kLeverageLimit = 1e-8;  // 1 - h_ii below this: the point alone fixes a coefficient
constexpr int kProbesPerSide = 20;       // hull leverage: a 20 x 20 grid over the points' bounding box
constexpr double kLineTolerance = 0.02;  // grid explanation: coordinates within 2% of the extent share a line
// Median of a Rayleigh distribution with per-axis sigma s is s * sqrt(2 ln 2).
const double kRayleighMedian = std::sqrt(2.0 * std::log(2.0));

double Rms(const std::vector<Eigen::Vector2d>& v) {
  if (v.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& e : v) sum += e.squaredNorm();
  return std::sqrt(sum / static_cast<double>(v.size()));
}

std::string Format(double value) {
  std::ostringstream out;
  out.precision(3);
  out << value;
  return out.str();
}

// How many rows (axis 1) or columns (axis 0) the points lie on, when they do lie on lines: sorted
// coordinates split where they jump by more than 2% of the extent, and every group spans at most
// 2% itself. A scatter is no set of lines (nullopt), however its coordinates cluster.
std::optional<int> DistinctLines(const std::vector<ReferencePoint>& points, int axis) {
  std::vector<double> v;
  for (const auto& p : points) v.push_back(p.point_in_floor_m[axis]);
  std::sort(v.begin(), v.end());
  if (v.empty()) return std::nullopt;
  const double tolerance = kLineTolerance * std::max(v.back() - v.front(), 1e-12);
  int lines = 1;
  double start = v.front();
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (v[i] - v[i - 1] > tolerance) {
      ++lines;
      start = v[i];
    } else if (v[i] - start > tolerance) {
      return std::nullopt;
    }
  }
  return lines;
}

// The explanation of a design that cannot determine an order, when the points lie on too few rows
// or columns; empty when that is not why.
std::string GridNote(const std::vector<ReferencePoint>& points, int order) {
  const auto rows = DistinctLines(points, 1), columns = DistinctLines(points, 0);
  std::string note;
  if (rows && *rows <= order) {
    note += " the points lie on " + std::to_string(*rows) + " rows, which cannot determine terms of degree " +
            std::to_string(*rows) + " or more in y;";
  }
  if (columns && *columns <= order) {
    note += " the points lie on " + std::to_string(*columns) + " columns, which cannot determine terms of degree " +
            std::to_string(*columns) + " or more in x;";
  }
  if (!note.empty()) note.pop_back();
  return note;
}

void CheckInput(const std::vector<ReferencePoint>& points) {
  if (points.size() < 4) {
    throw InputError("a floor calibration needs at least 4 reference points, the table has " +
                     std::to_string(points.size()));
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j) {
      const bool same_pixel = (points[i].pixel_in_image - points[j].pixel_in_image).norm() < 1e-9;
      const bool same_floor = (points[i].point_in_floor_m - points[j].point_in_floor_m).norm() < 1e-9;
      if (same_pixel && !same_floor) {
        throw InputError("points " + points[i].id + " and " + points[j].id +
                         " have the same pixel but different floor positions");
      }
      if (same_floor && !same_pixel && (points[i].pixel_in_image - points[j].pixel_in_image).norm() > 5.0) {
        // Same floor position seen at clearly different pixels: a typo in one of the two rows.
        throw InputError("points " + points[i].id + " and " + points[j].id +
                         " have the same floor position but pixels " +
                         Format((points[i].pixel_in_image - points[j].pixel_in_image).norm()) + " px apart");
      }
    }
  }
  auto spread = [&](auto get) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : points) mean += get(p);
    mean /= static_cast<double>(points.size());
    Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
    for (const auto& p : points) scatter += (get(p) - mean) * (get(p) - mean).transpose();
    const Eigen::Vector2d s = Eigen::JacobiSVD<Eigen::Matrix2d>(scatter).singularValues();
    return s[0] > 0.0 ? std::sqrt(s[1] / s[0]) : 0.0;
  };
  if (spread([](const ReferencePoint& p) { return p.pixel_in_image; }) < 1e-4) {
    throw InputError("the reference pixels are collinear: a floor calibration needs points spread in both directions");
  }
  if (spread([](const ReferencePoint& p) { return p.point_in_floor_m; }) < 1e-4) {
    throw InputError(
        "the reference floor points are collinear: a floor calibration needs points spread in both directions");
  }
}

// Andrew's monotone chain; counter-clockwise, no repeated end point.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

std::vector<Eigen::Vector2d> Pixels(const std::vector<ReferencePoint>& points) {
  std::vector<Eigen::Vector2d> pixels;
  for (const auto& p : points) pixels.push_back(p.pixel_in_image);
  return pixels;
}

// Per pixel: inside the convex hull of the others by at least a quarter of the points' mean
// spacing (sqrt(hull area / n)). A hull vertex is not; a point on a straight row along the edge,
// which a lens bows outward (a vertex) or inward (just inside) by a pixel or two, is not either;
// that leaves the points whose leave-one-out prediction is surrounded by others.
std::vector<bool> InteriorPoints(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector2d>& hull) {
  double twice_area = 0.0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    twice_area += a.x() * b.y() - a.y() * b.x();
  }
  const double spacing_px = std::sqrt(0.5 * std::abs(twice_area) / static_cast<double>(pixels.size()));
  std::vector<bool> interior;
  for (const auto& p : pixels) interior.push_back(InsideHull(hull, p, -0.25 * spacing_px));
  return interior;
}

// Where held-out points may lie: a regular grid over the bounding box of the pixels, kept inside
// their convex hull (the reference pixels themselves when the hull holds too few grid points).
std::vector<Eigen::Vector2d> HullProbes(const std::vector<Eigen::Vector2d>& pixels) {
  const std::vector<Eigen::Vector2d> hull = ConvexHull(pixels);
  Eigen::Vector2d lo = pixels.front(), hi = pixels.front();
  for (const auto& p : pixels) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  std::vector<Eigen::Vector2d> probes;
  for (int i = 0; i < kProbesPerSide; ++i) {
    for (int j = 0; j < kProbesPerSide; ++j) {
      const Eigen::Vector2d f((i + 0.5) / kProbesPerSide, (j + 0.5) / kProbesPerSide);
      const Eigen::Vector2d probe = lo + (hi - lo).cwiseProduct(f);
      if (InsideHull(hull, probe, 0.0)) probes.push_back(probe);
    }
  }
  return probes.size() >= 10 ? probes : pixels;
}

double MeanHullLeverage(const FloorModel& model, const std::vector<Eigen::Vector2d>& probes) {
  double sum = 0.0;
  for (const auto& p : probes) sum += model.PredictionLeverage(p).mean();
  return sum / static_cast<double>(probes.size());
}

// Judges a fitted model by its design: ill-conditioned (reported, never chosen by auto) when the
// condition number or the hull leverage is too high; `judge_condition` is false for a radial
// model with a polynomial correction, whose parameters overlap by construction.
void JudgeDesign(ModelFit& fit, const std::vector<ReferencePoint>& points, const FloorCalibrationConfig& config,
                 bool judge_condition, const std::string& grid) {
  fit.hull_leverage = MeanHullLeverage(fit.model, HullProbes(Pixels(points)));
  if (judge_condition && fit.condition_number > config.max_condition_number) {
    fit.ill_conditioned = true;
    fit.note = "ill-conditioned (condition number " + Format(fit.condition_number) +
               "): the points barely determine some terms" + (grid.empty() ? "" : ";" + grid);
  } else if (!(fit.hull_leverage <= config.max_hull_leverage)) {
    fit.ill_conditioned = true;
    fit.note = "between the points it knows less than one measurement tells (mean leverage " +
               Format(fit.hull_leverage) + " over their hull, limit " + Format(config.max_hull_leverage) + ")" +
               (grid.empty() ? "" : ":" + grid);
  }
}

void Expand(ModelFit& fit, const std::vector<ReferencePoint>& all, const std::vector<bool>& outlier) {
  std::vector<Eigen::Vector2d> residuals, loo;
  std::vector<double> leverage;
  std::size_t k = 0;
  const Eigen::Vector2d missing = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (outlier[i]) {
      const Eigen::Vector2d r =
          fit.supported ? Eigen::Vector2d(fit.model.Map(all[i].pixel_in_image) - all[i].point_in_floor_m) : missing;
      residuals.push_back(r);
      loo.push_back(r);
      leverage.push_back(0.0);
    } else {
      residuals.push_back(k < fit.residuals_m.size() ? fit.residuals_m[k] : missing);
      loo.push_back(k < fit.loo_residuals_m.size() ? fit.loo_residuals_m[k] : missing);
      leverage.push_back(k < fit.leverage.size() ? fit.leverage[k] : 0.0);
      ++k;
    }
  }
  fit.residuals_m = std::move(residuals);
  fit.loo_residuals_m = std::move(loo);
  fit.leverage = std::move(leverage);
}

// The model with the fewest effective parameters whose LOO RMS is within one standard error of the
// best: the relative standard error of an RMS estimated from n points is about 1 / sqrt(2 n).
const ModelFit* ChooseByLeaveOneOut(const std::vector<const ModelFit*>& candidates, std::size_t n) {
  const ModelFit* best = nullptr;
  for (const auto* c : candidates) {
    if (!best || c->loo_rms_m < best->loo_rms_m) best = c;
  }
  if (!best) return nullptr;
  // Plus 1 um, so that noise-free data (LOO at rounding level) also prefer the simpler model.
  const double limit = best->loo_rms_m * (1.0 + 1.0 / std::sqrt(2.0 * static_cast<double>(n))) + 1e-6;
  const ModelFit* chosen = best;
  for (const auto* c : candidates) {
    if (c->loo_rms_m <= limit && c->effective_parameters < chosen->effective_parameters) chosen = c;
  }
  return chosen;
}

// A LOO residual scaled to the noise of one measurement: e_loo sqrt(1 - h) = e / sqrt(1 - h), whose
// length is Rayleigh-distributed with the per-axis sigma for a linear model.
double Standardised(const ModelFit& fit, std::size_t i) {
  return fit.loo_residuals_m[i].norm() * std::sqrt(std::max(0.0, 1.0 - fit.leverage[i]));
}

double Median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

struct Candidates {
  std::vector<ModelFit> orders;
  ModelFit radial;
  std::vector<ModelFit> lens_models;
};

// Every model on offer, fitted to one set of points.
Candidates FitEveryModel(const std::vector<ReferencePoint>& points, const FloorCalibrationConfig& config) {
  Candidates c;
  for (int t = kMinPolynomialOrder; t <= kMaxPolynomialOrder; ++t)
    c.orders.push_back(FitPolynomialOrder(points, t, config));
  c.radial = FitRadial(points, LensTerms::kRadial2, 0, config);
  c.lens_models.push_back(
      FitRadial(points, LensTerms::kBrown5, 0, config, c.radial.supported ? &c.radial.model.radial : nullptr));
  // The corrections start from radial5 as fitted (refitting it when that did not converge, so that
  // its verdict carries over).
  const ModelFit& brown = c.lens_models.front();
  const std::optional<RadialFloorModel> lens =
      brown.supported && brown.converged ? std::optional(brown.model.radial) : std::nullopt;
  for (int q = 2; q <= kMaxCorrectionOrder; ++q) {
    c.lens_models.push_back(FitRadial(points, LensTerms::kBrown5, q, config, lens ? &*lens : nullptr));
  }
  return c;
}

}  // namespace

FloorModelChoice ParseFloorModelChoice(const std::string& text) {
  if (text == "auto") return FloorModelChoice::kAuto;
  if (text == "poly") return FloorModelChoice::kPolynomial;
  if (text == "radial") return FloorModelChoice::kRadial;
  throw InputError("model '" + text + "' is not one of poly, radial, auto");
}

void FloorCalibrationConfig::Validate() const {
  auto fail = [](const std::string& field, double value, const std::string& what) {
    throw InputError("calibration config: " + field + " = " + Format(value) + ": " + what);
  };
  if (order < 0 || order > kMaxPolynomialOrder) {
    throw InputError("order " + std::to_string(order) + " is outside 1.." + std::to_string(kMaxPolynomialOrder));
  }
  if (order > 0 && model == FloorModelChoice::kRadial) {
    throw InputError("order " + std::to_string(order) + " applies to the polynomial model only, not to radial");
  }
  if (!(outlier_k > 0.0) || !std::isfinite(outlier_k)) fail("outlier_k", outlier_k, "must be positive");
  if (!(family_wise_alpha > 0.0 && family_wise_alpha < 1.0)) {
    fail("family_wise_alpha", family_wise_alpha, "must lie in (0, 1)");
  }
  if (!(outlier_min_m >= 0.0) || !std::isfinite(outlier_min_m)) fail("outlier_min_m", outlier_min_m, "must be >= 0");
  if (!(max_outlier_fraction >= 0.0 && max_outlier_fraction < 0.5)) {
    fail("max_outlier_fraction", max_outlier_fraction, "must lie in [0, 0.5)");
  }
  if (!(max_condition_number > 1.0)) fail("max_condition_number", max_condition_number, "must exceed 1");
  if (!(max_hull_leverage > 0.0)) fail("max_hull_leverage", max_hull_leverage, "must be positive");
  if (refits != 0 && (refits < 2 || refits > 1000)) fail("refits", refits, "must be 0 or lie in 2..1000");
}

Eigen::Vector2d FloorModel::Map(const Eigen::Vector2d& pixel) const {
  switch (kind) {
    case FloorModelKind::kPolynomial:
      return polynomial.Map(pixel);
    case FloorModelKind::kRadial:
      return radial.Map(pixel);
    case FloorModelKind::kBlend:
      break;
  }
  Eigen::Vector2d floor = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < parts.size(); ++k) floor += weights[k] * parts[k].Map(pixel);
  return floor;
}

Eigen::Vector2d FloorModel::PredictionLeverage(const Eigen::Vector2d& pixel) const {
  if (kind == FloorModelKind::kBlend) {
    if (!(sigma_m > 0.0)) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
    return (StandardError(pixel) / sigma_m).cwiseAbs2();
  }
  if (unscaled_covariance.size() == 0) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  if (kind == FloorModelKind::kPolynomial) {
    const Eigen::VectorXd t = PolynomialTerms(polynomial.normalization.Apply(pixel), polynomial.order);
    const double h = std::max(0.0, t.dot(unscaled_covariance * t));
    return {h, h};
  }
  // Radial: first-order propagation through the analytic derivative of Map in the parameters.
  Eigen::Matrix<double, 2, Eigen::Dynamic> g;
  radial.Map(pixel, &g);
  const Eigen::Matrix2d h = g * unscaled_covariance * g.transpose();
  return {std::max(0.0, h(0, 0)), std::max(0.0, h(1, 1))};
}

Eigen::Vector2d FloorModel::StandardError(const Eigen::Vector2d& pixel) const {
  if (kind != FloorModelKind::kBlend) return sigma_m * PredictionLeverage(pixel).cwiseSqrt();
  // The parts were fitted to the same points, so their errors are strongly correlated: taken as
  // fully correlated, sum w_k se_k, which bounds the blend's standard error from above.
  Eigen::Vector2d se = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < parts.size(); ++k) se += weights[k] * parts[k].StandardError(pixel);
  return se;
}

int FloorModel::ParameterCount() const {
  switch (kind) {
    case FloorModelKind::kPolynomial:
      return 2 * PolynomialTermCount(polynomial.order);
    case FloorModelKind::kRadial:
      return radial.ParameterCount();
    case FloorModelKind::kBlend:
      break;
  }
  int count = 0;
  for (const auto& part : parts) count += part.ParameterCount();
  return count;
}

std::string FloorModel::Name() const {
  switch (kind) {
    case FloorModelKind::kPolynomial:
      return "poly" + std::to_string(polynomial.order);
    case FloorModelKind::kRadial:
      return radial.Name();
    case FloorModelKind::kBlend:
      break;
  }
  return "blend";
}

FloorModel FloorModel::ParameterChange(const Eigen::VectorXd& delta) const {
  FloorModel moved = *this;
  if (kind == FloorModelKind::kPolynomial) {
    const Eigen::Index terms = moved.polynomial.coefficients.rows();
    moved.polynomial.coefficients.col(0) += delta.head(terms);
    moved.polynomial.coefficients.col(1) += delta.segment(terms, terms);
  } else if (kind == FloorModelKind::kRadial) {
    moved.radial.SetParameters(radial.Parameters() + delta);
  }
  return moved;
}

// Least squares on the normalised design matrix A (n x N) by SVD: coefficients V S^-1 U^T b, the
// hat matrix U U^T, leave-one-out residuals e_i / (1 - h_ii) without refitting, and the
// unscaled covariance (A^T A)^-1 = V S^-2 V^T for predicted standard errors.
ModelFit FitPolynomialOrder(const std::vector<ReferencePoint>& points, int order,
                            const FloorCalibrationConfig& config) {
  ModelFit fit;
  fit.kind = FloorModelKind::kPolynomial;
  fit.order = order;
  fit.model.polynomial.order = order;  // named by Name() even when unsupported
  const int terms = PolynomialTermCount(order);
  fit.n_coeffs = terms;
  const auto n = static_cast<Eigen::Index>(points.size());
  if (n <= terms) {
    fit.note = "needs at least " + std::to_string(terms + 1) + " points for " + std::to_string(terms) +
               " coefficients per axis and a leave-one-out check, has " + std::to_string(n);
    return fit;
  }
  FloorPolynomial poly;
  poly.order = order;
  poly.normalization = PixelNormalization::FromPixels(Pixels(points));
  Eigen::MatrixXd a(n, terms);
  Eigen::MatrixX2d b(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    a.row(i) = PolynomialTerms(poly.normalization.Apply(points[i].pixel_in_image), order).transpose();
    b.row(i) = points[i].point_in_floor_m.transpose();
  }
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  fit.rank = static_cast<int>((s.array() > s[0] * kRankTolerance).count());
  fit.effective_parameters = 2 * fit.rank;
  fit.condition_number = s[terms - 1] > 0.0 ? s[0] / s[terms - 1] : std::numeric_limits<double>::infinity();
  const std::string grid = GridNote(points, order);
  if (fit.rank < terms) {
    fit.note = "rank deficient (rank " + std::to_string(fit.rank) + " of " + std::to_string(terms) +
               "): the points do not determine every term of order " + std::to_string(order) +
               (grid.empty() ? "" : ";" + grid);
    return fit;
  }
  const Eigen::MatrixXd& u = svd.matrixU();
  const Eigen::MatrixXd& v = svd.matrixV();
  const Eigen::VectorXd inv_s = s.cwiseInverse();
  poly.coefficients = v * inv_s.asDiagonal() * (u.transpose() * b);
  const Eigen::MatrixX2d residuals = a * poly.coefficients - b;
  double ssr = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double h = u.row(i).squaredNorm();
    if (1.0 - h < kLeverageLimit) {
      fit.note = "point " + points[i].id + " alone determines a coefficient of order " + std::to_string(order) +
                 " (leverage 1): no leave-one-out check possible";
      return fit;
    }
    const Eigen::Vector2d r = residuals.row(i).transpose();
    fit.residuals_m.push_back(r);
    fit.loo_residuals_m.push_back(r / (1.0 - h));
    fit.leverage.push_back(h);
    ssr += r.squaredNorm();
  }
  fit.supported = true;
  fit.fit_rms_m = Rms(fit.residuals_m);
  fit.loo_rms_m = Rms(fit.loo_residuals_m);
  fit.model.kind = FloorModelKind::kPolynomial;
  fit.model.polynomial = poly;
  fit.model.unscaled_covariance = v * inv_s.cwiseAbs2().asDiagonal() * v.transpose();
  fit.model.sigma_m = std::sqrt(ssr / (2.0 * static_cast<double>(n - terms)));
  JudgeDesign(fit, points, config, true, grid);
  return fit;
}

// Leave-one-out for the nonlinear model by the same hat-matrix identity, applied to the 2 x 2
// block of point i in H = J (J^T J)^+ J^T: e_loo = (I - H_ii)^-1 e_i. Exact for a linear model,
// first order for this one (checked against refitting in the tests). The SVD is of J with unit
// columns (the span, hence H, does not depend on the parameters' units), cut at rank.
ModelFit FitRadial(const std::vector<ReferencePoint>& points, LensTerms lens, int correction_order,
                   const FloorCalibrationConfig& config, const RadialFloorModel* start) {
  ModelFit fit;
  fit.kind = FloorModelKind::kRadial;
  RadialFloorModel shape;
  shape.lens = lens;
  shape.correction_order = correction_order;
  const int p = shape.ParameterCount();
  fit.n_coeffs = p / 2;
  fit.model.kind = FloorModelKind::kRadial;
  fit.model.radial = shape;  // named by Name() even when unsupported
  std::vector<Eigen::Vector2d> floor;
  for (const auto& point : points) floor.push_back(point.point_in_floor_m);
  const auto n = static_cast<Eigen::Index>(points.size());
  if (2 * n < p + 2) {
    fit.note = "needs at least " + std::to_string(p / 2 + 1) + " points for " + std::to_string(p) +
               " parameters and a leave-one-out check, has " + std::to_string(n);
    return fit;
  }
  const auto solved = FitRadialFloorModel(Pixels(points), floor, lens, correction_order, start);
  if (!solved) {
    fit.note =
        "needs at least " + std::to_string(kMinRadialPoints) + " points in general position, has " + std::to_string(n);
    return fit;
  }
  const Eigen::VectorXd norms = solved->jacobian.colwise().norm().cwiseMax(1e-300);
  const Eigen::MatrixXd unit = solved->jacobian * norms.cwiseInverse().asDiagonal();
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(unit, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  fit.rank = static_cast<int>((s.array() > s[0] * kRankTolerance).count());
  fit.effective_parameters = fit.rank;
  fit.condition_number = s[p - 1] > 0.0 ? s[0] / s[p - 1] : std::numeric_limits<double>::infinity();
  const bool overlapping = correction_order > 0;  // a correction shares directions with the lens terms
  if (fit.rank < p && !overlapping) {
    fit.note = "rank deficient (rank " + std::to_string(fit.rank) + " of " + std::to_string(p) + ")";
    return fit;
  }
  const Eigen::MatrixXd u = svd.matrixU().leftCols(fit.rank);
  const Eigen::MatrixXd v = svd.matrixV().leftCols(fit.rank);
  double ssr = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Matrix2d h = u.middleRows<2>(2 * i) * u.middleRows<2>(2 * i).transpose();
    const Eigen::Matrix2d i_minus_h = Eigen::Matrix2d::Identity() - h;
    if (std::abs(i_minus_h.determinant()) < kLeverageLimit) {
      fit.note = "point " + points[static_cast<std::size_t>(i)].id + " alone determines a parameter (leverage 1)";
      fit.residuals_m.clear();
      fit.loo_residuals_m.clear();
      fit.leverage.clear();
      return fit;
    }
    const Eigen::Vector2d r = solved->model.Map(points[static_cast<std::size_t>(i)].pixel_in_image) -
                              points[static_cast<std::size_t>(i)].point_in_floor_m;
    fit.residuals_m.push_back(r);
    fit.loo_residuals_m.push_back(i_minus_h.inverse() * r);
    fit.leverage.push_back(0.5 * h.trace());
    ssr += r.squaredNorm();
  }
  fit.supported = true;
  fit.fit_rms_m = Rms(fit.residuals_m);
  fit.loo_rms_m = Rms(fit.loo_residuals_m);
  fit.model.kind = FloorModelKind::kRadial;
  fit.model.radial = solved->model;
  const Eigen::MatrixXd scaled_v = norms.cwiseInverse().asDiagonal() * v;
  fit.model.unscaled_covariance =
      scaled_v * s.head(fit.rank).cwiseAbs2().cwiseInverse().asDiagonal() * scaled_v.transpose();
  // Two pseudo-observations of the centre prior count as data.
  const double dof = 2.0 * static_cast<double>(n) + 2.0 - static_cast<double>(fit.rank);
  fit.model.sigma_m = std::sqrt(ssr / dof);
  JudgeDesign(fit, points, config, !overlapping, "");
  fit.converged = solved->converged;
  if (!solved->converged) {
    fit.ill_conditioned = true;
    fit.note = "Levenberg-Marquardt did not converge (" + std::to_string(solved->iterations) +
               " iterations, gradient cosine " + Format(solved->gradient_cosine) + ")";
  }
  return fit;
}

bool InsideHull(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& q, double margin_px) {
  if (hull.size() < 3) return false;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    const Eigen::Vector2d edge = b - a;
    const double cross = edge.x() * (q.y() - a.y()) - edge.y() * (q.x() - a.x());
    if (cross < -margin_px * edge.norm()) return false;  // right of a counter-clockwise edge
  }
  return true;
}

FloorCalibrationResult CalibrateFloor(const std::vector<ReferencePoint>& points, const FloorCalibrationConfig& config) {
  config.Validate();
  CheckInput(points);
  const bool fixed_order = config.order > 0;
  if (fixed_order && static_cast<int>(points.size()) <= PolynomialTermCount(config.order)) {
    throw InputError("order " + std::to_string(config.order) + " needs at least " +
                     std::to_string(PolynomialTermCount(config.order) + 1) + " reference points (" +
                     std::to_string(PolynomialTermCount(config.order)) + " coefficients per axis), the table has " +
                     std::to_string(points.size()));
  }
  const bool want_poly = config.model != FloorModelChoice::kRadial;
  const bool want_radial = config.model != FloorModelChoice::kPolynomial && !fixed_order;

  FloorCalibrationResult result;
  result.outlier.assign(points.size(), false);
  const auto max_outliers = static_cast<std::size_t>(config.max_outlier_fraction * static_cast<double>(points.size()));
  // Family-wise: a clean table of n points exceeds k sigmas anywhere with probability about
  // n exp(-k^2 / 2) (Rayleigh tail), which is alpha at k = sqrt(2 ln(n / alpha)).
  const double k = std::max(config.outlier_k,
                            std::sqrt(2.0 * std::log(static_cast<double>(points.size()) / config.family_wise_alpha)));
  Candidates fits;
  std::vector<ReferencePoint> inliers;
  std::optional<double> sigma;  // robust per-axis sigma of the best model's standardised LOO residuals
  while (true) {
    inliers.clear();
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!result.outlier[i]) inliers.push_back(points[i]);
    }
    fits = FitEveryModel(inliers, config);
    // The judge: the sound model with the lowest LOO RMS, whichever family.
    const ModelFit* best = nullptr;
    auto consider = [&best](const ModelFit& f) {
      if (f.supported && !f.ill_conditioned && (!best || f.loo_rms_m < best->loo_rms_m)) best = &f;
    };
    for (const auto& f : fits.orders) consider(f);
    consider(fits.radial);
    for (const auto& f : fits.lens_models) consider(f);
    if (!best && fixed_order && fits.orders[config.order - 1].supported) best = &fits.orders[config.order - 1];
    if (!best) break;
    result.best_model = best->model.Name();
    std::vector<double> z;
    for (std::size_t i = 0; i < inliers.size(); ++i) z.push_back(Standardised(*best, i));
    sigma = Median(z) / kRayleighMedian;
    result.outlier_limit_m = std::max(k * *sigma, config.outlier_min_m);
    const auto worst = static_cast<std::size_t>(std::max_element(z.begin(), z.end()) - z.begin());
    const bool gross = z[worst] > k * *sigma && best->loo_residuals_m[worst].norm() > config.outlier_min_m;
    const std::size_t flagged = points.size() - inliers.size();
    if (!gross || flagged + 1 > max_outliers) break;
    std::size_t j = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (result.outlier[i]) continue;
      if (j++ == worst) {
        result.outlier[i] = true;
        break;
      }
    }
  }

  const std::vector<Eigen::Vector2d> inlier_pixels = Pixels(inliers);
  result.hull_px = ConvexHull(inlier_pixels);
  const std::vector<bool> interior = InteriorPoints(inlier_pixels, result.hull_px);
  const auto set_interior_loo = [&interior](ModelFit& f) {
    if (f.supported) f.interior_loo_rms_m = LooRms(f, interior);
  };
  for (auto& f : fits.orders) set_interior_loo(f);
  set_interior_loo(fits.radial);
  for (auto& f : fits.lens_models) set_interior_loo(f);

  const ModelFit* chosen = nullptr;
  std::optional<ModelFit> blend;
  if (fixed_order) {
    chosen = &fits.orders[config.order - 1];
    if (!chosen->supported) {
      throw InputError("order " + std::to_string(config.order) + " cannot be fitted: " + chosen->note);
    }
  } else {
    std::vector<const ModelFit*> candidates;
    auto offer = [&candidates](const ModelFit& f) {
      if (f.supported && !f.ill_conditioned) candidates.push_back(&f);
    };
    if (want_poly) {
      for (const auto& f : fits.orders) offer(f);
    }
    if (want_radial) {
      offer(fits.radial);
      for (const auto& f : fits.lens_models) offer(f);
    }
    chosen = ChooseByLeaveOneOut(candidates, inliers.size());
    if (!chosen) {
      const std::string why = want_poly ? fits.orders[0].note : fits.radial.note;
      throw InputError("no model can be fitted to the " + std::to_string(inliers.size()) +
                       " reference points: " + (why.empty() ? "every model is ill-conditioned" : why));
    }
    // Model auto: the sound models near the best blended by their leave-one-out residuals
    // (stacking), when that predicts the left-out points better than the model chosen alone
    // (docs/calibration.md). A model is used inside the hull of its points, where a hull vertex's
    // leave-one-out residual, an extrapolation, says little: all three decisions are judged by the
    // points inside the hull of the others when there are enough of them.
    if (config.model == FloorModelChoice::kAuto && candidates.size() >= 2) {
      const auto inside = static_cast<int>(std::count(interior.begin(), interior.end(), true));
      result.blend_judged_inside = inside >= kMinInteriorPoints;
      const std::vector<bool> judged = result.blend_judged_inside ? interior : std::vector<bool>{};
      double best_loo = LooRms(*chosen, judged);
      for (const ModelFit* c : candidates) best_loo = std::min(best_loo, LooRms(*c, judged));
      std::vector<const ModelFit*> near;
      for (const ModelFit* c : candidates)
        if (LooRms(*c, judged) <= kBlendLooFactor * best_loo) near.push_back(c);
      blend = near.size() >= 2 ? BlendFit(near, StackingWeights(near, judged)) : *chosen;
      if (blend->kind == FloorModelKind::kBlend && LooRms(*blend, judged) < LooRms(*chosen, judged)) chosen = &*blend;
    }
  }
  result.chosen = *chosen;
  if (result.chosen.supported) result.chosen.interior_loo_rms_m = LooRms(result.chosen, interior);
  result.inliers = inliers.size();
  FloorModel& model = result.chosen.model;
  // RefitDeltas returns none for config.refits = 0.
  if (model.kind == FloorModelKind::kRadial) {
    const auto deltas = RefitDeltas({&model}, model.sigma_m, Pixels(inliers), config.refits);
    if (!deltas.empty()) model.refit_deltas = deltas.front();
  } else if (model.kind == FloorModelKind::kBlend) {
    std::vector<const FloorModel*> parts;
    for (const auto& p : model.parts) parts.push_back(&p);
    const auto deltas = RefitDeltas(parts, model.sigma_m, Pixels(inliers), config.refits);
    for (std::size_t part = 0; part < deltas.size(); ++part) model.parts[part].refit_deltas = deltas[part];
  }
  for (std::size_t i = 0; sigma && i < inliers.size(); ++i) {
    if (Standardised(result.chosen, i) > k * *sigma && result.chosen.loo_residuals_m[i].norm() > config.outlier_min_m) {
      result.model_error_ids.push_back(inliers[i].id);
    }
  }
  result.orders = std::move(fits.orders);
  result.radial = std::move(fits.radial);
  result.lens_models = std::move(fits.lens_models);
  for (auto& f : result.orders) Expand(f, points, result.outlier);
  Expand(*result.radial, points, result.outlier);
  for (auto& f : result.lens_models) Expand(f, points, result.outlier);
  Expand(result.chosen, points, result.outlier);
  result.interior.assign(points.size(), false);
  for (std::size_t i = 0, j = 0; i < points.size(); ++i) {
    if (result.outlier[i]) {
      result.outlier_ids.push_back(points[i].id);
    } else {
      result.interior[i] = interior[j++];
    }
  }
  return result;
}

}  // namespace navcal::core
