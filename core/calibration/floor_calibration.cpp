#include "core/calibration/floor_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "core/base/error.hpp"

namespace navcal::core {
namespace {

constexpr double kRankTolerance = 1e-9;  // relative singular value below which a direction is absent
constexpr double kLeverageLimit = 1e-8;  // 1 - h_ii below this: the point alone fixes a coefficient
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

// Distinct values of one coordinate, clustering values closer than 2% of the extent: how many
// rows (or columns) of points a grid has.
int DistinctLines(const std::vector<ReferencePoint>& points, int axis) {
  std::vector<double> v;
  for (const auto& p : points) v.push_back(p.point_in_floor_m[axis]);
  std::sort(v.begin(), v.end());
  if (v.empty()) return 0;
  const double gap = 0.02 * std::max(v.back() - v.front(), 1e-12);
  int lines = 1;
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (v[i] - v[i - 1] > gap) ++lines;
  }
  return lines;
}

std::string GridNote(const std::vector<ReferencePoint>& points, int order) {
  const int rows = DistinctLines(points, 1), columns = DistinctLines(points, 0);
  std::string note;
  if (rows <= order) {
    note += " the points lie on " + std::to_string(rows) + " rows, which cannot determine terms of degree " +
            std::to_string(rows) + " or more in y;";
  }
  if (columns <= order) {
    note += " the points lie on " + std::to_string(columns) + " columns, which cannot determine terms of degree " +
            std::to_string(columns) + " or more in x;";
  }
  if (!note.empty()) note.pop_back();
  return note;
}

void Expand(ModelFit& fit, const std::vector<ReferencePoint>& all, const std::vector<bool>& outlier) {
  std::vector<Eigen::Vector2d> residuals, loo;
  std::size_t k = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (outlier[i]) {
      const Eigen::Vector2d r = fit.supported
                                    ? Eigen::Vector2d(fit.model.Map(all[i].pixel_in_image) - all[i].point_in_floor_m)
                                    : Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
      residuals.push_back(r);
      loo.push_back(r);
    } else {
      residuals.push_back(k < fit.residuals_m.size() ? fit.residuals_m[k] : Eigen::Vector2d::Constant(NAN));
      loo.push_back(k < fit.loo_residuals_m.size() ? fit.loo_residuals_m[k] : Eigen::Vector2d::Constant(NAN));
      ++k;
    }
  }
  fit.residuals_m = std::move(residuals);
  fit.loo_residuals_m = std::move(loo);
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

// The model with the fewest parameters whose LOO RMS is within one standard error of the best:
// the relative standard error of an RMS estimated from n points is about 1 / sqrt(2 n).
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
    if (c->loo_rms_m <= limit && c->model.ParameterCount() < chosen->model.ParameterCount()) chosen = c;
  }
  return chosen;
}

}  // namespace

Eigen::Vector2d FloorModel::Map(const Eigen::Vector2d& pixel) const {
  return kind == FloorModelKind::kPolynomial ? polynomial.Map(pixel) : radial.Map(pixel);
}

Eigen::Vector2d FloorModel::StandardError(const Eigen::Vector2d& pixel) const {
  if (unscaled_covariance.size() == 0) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  if (kind == FloorModelKind::kPolynomial) {
    const Eigen::VectorXd t = PolynomialTerms(polynomial.normalization.Apply(pixel), polynomial.order);
    const double se = sigma_m * std::sqrt(std::max(0.0, t.dot(unscaled_covariance * t)));
    return {se, se};
  }
  // Radial: first-order propagation through a numerical derivative of Map in the parameters.
  const Eigen::VectorXd theta = radial.Parameters();
  Eigen::Matrix<double, 2, Eigen::Dynamic> g(2, theta.size());
  RadialFloorModel probe = radial;
  for (Eigen::Index i = 0; i < theta.size(); ++i) {
    const double h = 1e-6 * std::max(std::abs(theta[i]), 1.0);
    Eigen::VectorXd t = theta;
    t[i] += h;
    probe.SetParameters(t);
    const Eigen::Vector2d plus = probe.Map(pixel);
    t[i] -= 2 * h;
    probe.SetParameters(t);
    g.col(i) = (plus - probe.Map(pixel)) / (2 * h);
  }
  const Eigen::Matrix2d cov = sigma_m * sigma_m * g * unscaled_covariance * g.transpose();
  return {std::sqrt(std::max(0.0, cov(0, 0))), std::sqrt(std::max(0.0, cov(1, 1)))};
}

int FloorModel::ParameterCount() const {
  return kind == FloorModelKind::kPolynomial ? 2 * PolynomialTermCount(polynomial.order)
                                             : RadialFloorModel::kParameterCount;
}

std::string FloorModel::Name() const {
  return kind == FloorModelKind::kPolynomial ? "poly" + std::to_string(polynomial.order) : "radial";
}

// Least squares on the normalised design matrix A (n x N) by SVD: coefficients V S^-1 U^T b, the
// hat matrix U U^T, leave-one-out residuals e_i / (1 - h_ii) without refitting, and the
// unscaled covariance (A^T A)^-1 = V S^-2 V^T for predicted standard errors.
ModelFit FitPolynomialOrder(const std::vector<ReferencePoint>& points, int order, double max_condition_number) {
  ModelFit fit;
  fit.kind = FloorModelKind::kPolynomial;
  fit.order = order;
  const int terms = PolynomialTermCount(order);
  fit.n_coeffs = terms;
  const auto n = static_cast<Eigen::Index>(points.size());
  if (n <= terms) {
    fit.note = "needs at least " + std::to_string(terms + 1) + " points for " + std::to_string(terms) +
               " coefficients per axis and a leave-one-out check, has " + std::to_string(n);
    return fit;
  }
  std::vector<Eigen::Vector2d> pixels;
  for (const auto& p : points) pixels.push_back(p.pixel_in_image);
  FloorPolynomial poly;
  poly.order = order;
  poly.normalization = PixelNormalization::FromPixels(pixels);
  Eigen::MatrixXd a(n, terms);
  Eigen::MatrixX2d b(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    a.row(i) = PolynomialTerms(poly.normalization.Apply(points[i].pixel_in_image), order).transpose();
    b.row(i) = points[i].point_in_floor_m.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  fit.rank = static_cast<int>((s.array() > s[0] * kRankTolerance).count());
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
    ssr += r.squaredNorm();
  }
  fit.supported = true;
  fit.fit_rms_m = Rms(fit.residuals_m);
  fit.loo_rms_m = Rms(fit.loo_residuals_m);
  if (fit.condition_number > max_condition_number) {
    fit.ill_conditioned = true;
    fit.note = "ill-conditioned (condition number " + Format(fit.condition_number) +
               "): the points barely determine some terms" + (grid.empty() ? "" : ";" + grid);
  } else if (!grid.empty()) {
    fit.ill_conditioned = true;
    fit.note = "determined only through the scatter of the points:" + grid;
  }
  fit.model.kind = FloorModelKind::kPolynomial;
  fit.model.polynomial = poly;
  fit.model.unscaled_covariance = v * inv_s.cwiseAbs2().asDiagonal() * v.transpose();
  fit.model.sigma_m = std::sqrt(ssr / (2.0 * static_cast<double>(n - terms)));
  return fit;
}

// Leave-one-out for the nonlinear model by the same hat-matrix identity, applied to the 2 x 2
// block of point i in H = J (J^T J)^-1 J^T: e_loo = (I - H_ii)^-1 e_i. Exact for a linear model,
// first order for this one (checked against refitting in the tests).
ModelFit FitRadial(const std::vector<ReferencePoint>& points) {
  ModelFit fit;
  fit.kind = FloorModelKind::kRadial;
  fit.n_coeffs = RadialFloorModel::kParameterCount / 2;
  std::vector<Eigen::Vector2d> pixels, floor;
  for (const auto& p : points) {
    pixels.push_back(p.pixel_in_image);
    floor.push_back(p.point_in_floor_m);
  }
  const auto solved = FitRadialFloorModel(pixels, floor);
  if (!solved) {
    fit.note = "needs at least 8 points in general position, has " + std::to_string(points.size());
    return fit;
  }
  const Eigen::MatrixXd& j = solved->jacobian;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  const Eigen::Index p = s.size();
  fit.rank = static_cast<int>((s.array() > s[0] * kRankTolerance).count());
  fit.condition_number = s[p - 1] > 0.0 ? s[0] / s[p - 1] : std::numeric_limits<double>::infinity();
  if (fit.rank < p) {
    fit.note = "rank deficient (rank " + std::to_string(fit.rank) + " of " + std::to_string(p) + ")";
    return fit;
  }
  const Eigen::MatrixXd& u = svd.matrixU();
  double ssr = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Index row = 2 * static_cast<Eigen::Index>(i);
    const Eigen::Matrix2d h = u.middleRows(row, 2) * u.middleRows(row, 2).transpose();
    const Eigen::Matrix2d i_minus_h = Eigen::Matrix2d::Identity() - h;
    if (std::abs(i_minus_h.determinant()) < kLeverageLimit) {
      fit.note = "point " + points[i].id + " alone determines a parameter (leverage 1)";
      return fit;
    }
    const Eigen::Vector2d r = solved->model.Map(points[i].pixel_in_image) - points[i].point_in_floor_m;
    fit.residuals_m.push_back(r);
    fit.loo_residuals_m.push_back(i_minus_h.inverse() * r);
    ssr += r.squaredNorm();
  }
  fit.supported = true;
  if (!solved->converged) fit.note = "Levenberg-Marquardt did not converge";
  fit.fit_rms_m = Rms(fit.residuals_m);
  fit.loo_rms_m = Rms(fit.loo_residuals_m);
  fit.model.kind = FloorModelKind::kRadial;
  fit.model.radial = solved->model;
  fit.model.unscaled_covariance = svd.matrixV() * s.cwiseAbs2().cwiseInverse().asDiagonal() * svd.matrixV().transpose();
  // Two pseudo-observations of the centre prior count as data.
  const double dof = 2.0 * static_cast<double>(points.size()) + 2.0 - static_cast<double>(p);
  fit.model.sigma_m = std::sqrt(ssr / dof);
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
  if (config.order < 0 || config.order > kMaxPolynomialOrder) {
    throw InputError("order " + std::to_string(config.order) + " is outside 1.." + std::to_string(kMaxPolynomialOrder));
  }
  if (config.model != "poly" && config.model != "radial" && config.model != "auto") {
    throw InputError("model '" + config.model + "' is not one of poly, radial, auto");
  }
  CheckInput(points);
  const bool fixed_order = config.order > 0 && config.model != "radial";
  if (fixed_order && static_cast<int>(points.size()) <= PolynomialTermCount(config.order)) {
    throw InputError("order " + std::to_string(config.order) + " needs at least " +
                     std::to_string(PolynomialTermCount(config.order) + 1) + " reference points (" +
                     std::to_string(PolynomialTermCount(config.order)) + " coefficients per axis), the table has " +
                     std::to_string(points.size()));
  }
  const bool want_radial = config.model == "radial" || (config.model == "auto" && !fixed_order);
  const bool want_poly = config.model != "radial";

  FloorCalibrationResult result;
  result.outlier.assign(points.size(), false);
  const auto max_outliers = static_cast<std::size_t>(config.max_outlier_fraction * static_cast<double>(points.size()));
  while (true) {
    std::vector<ReferencePoint> inliers;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!result.outlier[i]) inliers.push_back(points[i]);
    }
    result.orders.clear();
    for (int t = kMinPolynomialOrder; t <= kMaxPolynomialOrder; ++t) {
      result.orders.push_back(FitPolynomialOrder(inliers, t, config.max_condition_number));
    }
    result.radial.reset();
    if (want_radial) result.radial = FitRadial(inliers);

    const ModelFit* chosen = nullptr;
    if (fixed_order) {
      chosen = &result.orders[config.order - 1];
      if (!chosen->supported)
        throw InputError("order " + std::to_string(config.order) + " cannot be fitted: " + chosen->note);
    } else if (config.model == "radial") {
      chosen = &*result.radial;
      if (!chosen->supported) throw InputError("the radial model cannot be fitted: " + chosen->note);
    } else {
      std::vector<const ModelFit*> candidates;
      if (want_poly) {
        for (const auto& f : result.orders) {
          if (f.supported && !f.ill_conditioned) candidates.push_back(&f);
        }
      }
      if (result.radial && result.radial->supported && !result.radial->ill_conditioned)
        candidates.push_back(&*result.radial);
      chosen = ChooseByLeaveOneOut(candidates, inliers.size());
      if (!chosen) {
        throw InputError("no model can be fitted to the " + std::to_string(inliers.size()) +
                         " reference points: " + result.orders[0].note);
      }
    }
    result.chosen = *chosen;
    result.inliers = inliers.size();

    // Outliers: the worst leave-one-out residual against a robust (median-based) sigma.
    std::vector<double> norms;
    for (const auto& r : chosen->loo_residuals_m) norms.push_back(r.norm());
    std::vector<double> sorted = norms;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double sigma = sorted[sorted.size() / 2] / kRayleighMedian;
    const auto worst = static_cast<std::size_t>(std::max_element(norms.begin(), norms.end()) - norms.begin());
    const double limit = std::max(config.outlier_k * sigma, config.outlier_min_m);
    const std::size_t flagged = points.size() - inliers.size();
    if (norms[worst] <= limit || flagged + 1 > max_outliers) break;
    std::size_t k = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (result.outlier[i]) continue;
      if (k++ == worst) {
        result.outlier[i] = true;
        break;
      }
    }
  }
  for (auto& f : result.orders) Expand(f, points, result.outlier);
  if (result.radial) Expand(*result.radial, points, result.outlier);
  Expand(result.chosen, points, result.outlier);
  std::vector<Eigen::Vector2d> inlier_pixels;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (result.outlier[i]) {
      result.outlier_ids.push_back(points[i].id);
    } else {
      inlier_pixels.push_back(points[i].pixel_in_image);
    }
  }
  result.hull_px = ConvexHull(inlier_pixels);
  return result;
}

}  // namespace navcal::core
