#include "core/calibration/radial_floor_model.hpp"

#include <Eigen/QR>

#include "core/base/levenberg_marquardt.hpp"

namespace navcal::core {
namespace {

// Moving the distortion centre by one normalisation scale (about half the image) costs as much
// as a 1 mm residual: negligible against real distortion data, enough to fix the centre when
// the image shows no distortion at all.
constexpr double kCentrePriorM = 0.001;

int LensTermCount(LensTerms lens) { return lens == LensTerms::kRadial2 ? 2 : 5; }

// Direct linear transform with h33 = 1: x' (h31 u + h32 v + 1) = h11 u + h12 v + h13, same for y'.
std::optional<Eigen::Matrix3d> InitialHomography(const std::vector<Eigen::Vector2d>& normalized,
                                                 const std::vector<Eigen::Vector2d>& floor_m) {
  const Eigen::Index n = static_cast<Eigen::Index>(normalized.size());
  Eigen::MatrixXd a(2 * n, 8);
  Eigen::VectorXd b(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = normalized[i].x(), v = normalized[i].y(), x = floor_m[i].x(), y = floor_m[i].y();
    a.row(2 * i) << u, v, 1, 0, 0, 0, -u * x, -v * x;
    a.row(2 * i + 1) << 0, 0, 0, u, v, 1, -u * y, -v * y;
    b[2 * i] = x;
    b[2 * i + 1] = y;
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  qr.setThreshold(1e-10);
  if (qr.rank() < 8) return std::nullopt;
  const Eigen::VectorXd h = qr.solve(b);
  Eigen::Matrix3d hm;
  hm << h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], 1.0;
  return hm;
}

}  // namespace

int RadialFloorModel::CorrectionTermCount() const {
  return correction_order >= 2 ? PolynomialTermCount(correction_order) - 3 : 0;
}

int RadialFloorModel::ParameterCount() const { return 8 + LensTermCount(lens) + 2 + 2 * CorrectionTermCount(); }

std::string RadialFloorModel::Name() const {
  std::string name = lens == LensTerms::kRadial2 ? "radial" : "radial5";
  if (correction_order > 0) name += "+poly" + std::to_string(correction_order);
  return name;
}

Eigen::Vector2d RadialFloorModel::Map(const Eigen::Vector2d& p) const { return Map(p, nullptr); }

// The chain of derivatives: floor = f(n(u(p; lens, c)); H) + C^T m. With w = 1 / h_z,
//   d f / d H(row r, col k) = w n~_k e_r (r = 0, 1), d f / d h3k = -w f n~_k,
//   d f / d u = A / s, A = w (H_2x2 - f H(2, 0:2)),
//   d u / d k_j = d r2^j, d u / d p1 = s (2 qx qy, r2 + 2 qy^2), d u / d p2 = s (r2 + 2 qx^2, 2 qx qy),
//   d u / d c = -(R I + 2 R' d q^T / s + dT/dq), R = k1 r2 + k2 r2^2 + k3 r2^3, R' = dR / dr2.
Eigen::Vector2d RadialFloorModel::Map(const Eigen::Vector2d& p, Eigen::Matrix<double, 2, Eigen::Dynamic>* j) const {
  const double s = normalization.scale_px;
  const Eigen::Vector2d d = p - centre_px;
  const Eigen::Vector2d q = d / s;
  const double r2 = q.squaredNorm();
  const double radial = r2 * (k1 + r2 * (k2 + r2 * k3));
  const Eigen::Vector2d tangential(2.0 * p1 * q.x() * q.y() + p2 * (r2 + 2.0 * q.x() * q.x()),
                                   p1 * (r2 + 2.0 * q.y() * q.y()) + 2.0 * p2 * q.x() * q.y());
  const Eigen::Vector2d u = p + d * radial + s * tangential;
  const Eigen::Vector2d n = normalization.Apply(u);
  const Eigen::Vector3d h = floor_from_undistorted * Eigen::Vector3d(n.x(), n.y(), 1.0);
  const Eigen::Vector2d f = h.head<2>() / h.z();
  Eigen::Vector2d out = f;
  Eigen::VectorXd m;
  const int terms = CorrectionTermCount();
  if (terms > 0) {
    m = PolynomialTerms(normalization.Apply(p), correction_order).tail(terms);
    out += correction.transpose() * m;
  }
  if (!j) return out;
  j->setZero(2, ParameterCount());
  const double w = 1.0 / h.z();
  const Eigen::Vector3d nh(n.x(), n.y(), 1.0);
  j->block<1, 3>(0, 0) = w * nh.transpose();
  j->block<1, 3>(1, 3) = w * nh.transpose();
  j->col(6) = -w * n.x() * f;
  j->col(7) = -w * n.y() * f;
  const Eigen::Matrix2d a =
      w * (floor_from_undistorted.topLeftCorner<2, 2>() - f * floor_from_undistorted.block<1, 2>(2, 0));
  const Eigen::Matrix2d b = a / s;
  int col = 8;
  j->col(col++) = b * d * r2;
  j->col(col++) = b * d * (r2 * r2);
  if (lens == LensTerms::kBrown5) {
    j->col(col++) = b * d * (r2 * r2 * r2);
    j->col(col++) = b * (s * Eigen::Vector2d(2.0 * q.x() * q.y(), r2 + 2.0 * q.y() * q.y()));
    j->col(col++) = b * (s * Eigen::Vector2d(r2 + 2.0 * q.x() * q.x(), 2.0 * q.x() * q.y()));
  }
  const double radial_slope = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);
  Eigen::Matrix2d dt_dq;
  dt_dq << 2.0 * p1 * q.y() + 6.0 * p2 * q.x(), 2.0 * p1 * q.x() + 2.0 * p2 * q.y(),
      2.0 * p1 * q.x() + 2.0 * p2 * q.y(), 6.0 * p1 * q.y() + 2.0 * p2 * q.x();
  const Eigen::Matrix2d du_dc =
      -(radial * Eigen::Matrix2d::Identity() + (2.0 * radial_slope / s) * d * q.transpose() + dt_dq);
  j->middleCols<2>(col) = b * du_dc;
  col += 2;
  if (terms > 0) {
    j->block(0, col, 1, terms) = m.transpose();
    j->block(1, col + terms, 1, terms) = m.transpose();
  }
  return out;
}

Eigen::VectorXd RadialFloorModel::Parameters() const {
  Eigen::VectorXd theta(ParameterCount());
  const Eigen::Matrix3d& h = floor_from_undistorted;
  theta.head<8>() << h(0, 0), h(0, 1), h(0, 2), h(1, 0), h(1, 1), h(1, 2), h(2, 0), h(2, 1);
  int i = 8;
  theta[i++] = k1;
  theta[i++] = k2;
  if (lens == LensTerms::kBrown5) {
    theta[i++] = k3;
    theta[i++] = p1;
    theta[i++] = p2;
  }
  theta[i++] = centre_px.x();
  theta[i++] = centre_px.y();
  const int terms = CorrectionTermCount();
  if (terms > 0) {
    theta.segment(i, terms) = correction.col(0);
    theta.segment(i + terms, terms) = correction.col(1);
  }
  return theta;
}

void RadialFloorModel::SetParameters(const Eigen::VectorXd& t) {
  floor_from_undistorted << t[0], t[1], t[2], t[3], t[4], t[5], t[6], t[7], 1.0;
  int i = 8;
  k1 = t[i++];
  k2 = t[i++];
  if (lens == LensTerms::kBrown5) {
    k3 = t[i++];
    p1 = t[i++];
    p2 = t[i++];
  } else {
    k3 = p1 = p2 = 0.0;
  }
  centre_px = {t[i], t[i + 1]};
  i += 2;
  const int terms = CorrectionTermCount();
  correction.resize(terms, 2);
  if (terms > 0) {
    correction.col(0) = t.segment(i, terms);
    correction.col(1) = t.segment(i + terms, terms);
  }
}

namespace {

// The two rows of the weak prior on the distortion centre (see kCentrePriorM), in the Jacobian of
// a model with `parameters` parameters whose centre starts at column `centre`.
void CentrePriorRows(Eigen::MatrixXd& jacobian, Eigen::Index centre, double scale_px) {
  jacobian.bottomRows<2>().setZero();
  jacobian.block<2, 2>(jacobian.rows() - 2, centre) = (kCentrePriorM / scale_px) * Eigen::Matrix2d::Identity();
}

// The correction stage: the lens part stays as fitted, the polynomial of degree 2..order is the
// linear least-squares fit of what it leaves. The Jacobian is that of the whole model, so that
// leave-one-out and covariance see every parameter.
RadialFit FitCorrection(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector2d>& floor_m,
                        RadialFloorModel model, int correction_order) {
  model.correction_order = correction_order;
  const int terms = model.CorrectionTermCount();
  const auto n = static_cast<Eigen::Index>(pixels.size());
  Eigen::MatrixXd m(n, terms);
  Eigen::MatrixX2d left(n, 2);
  model.correction = Eigen::MatrixX2d::Zero(terms, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    m.row(i) = PolynomialTerms(model.normalization.Apply(pixels[i]), correction_order).tail(terms).transpose();
    left.row(i) = (floor_m[i] - model.Map(pixels[i])).transpose();
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(m);
  model.correction = qr.solve(left);
  RadialFit fit;
  fit.model = model;
  fit.converged = true;  // linear: solved, not iterated
  fit.jacobian.resize(2 * n + 2, model.ParameterCount());
  Eigen::Matrix<double, 2, Eigen::Dynamic> point_jacobian;
  for (Eigen::Index i = 0; i < n; ++i) {
    model.Map(pixels[i], &point_jacobian);
    fit.jacobian.middleRows<2>(2 * i) = point_jacobian;
  }
  CentrePriorRows(fit.jacobian, model.ParameterCount() - 2 - 2 * terms, model.normalization.scale_px);
  return fit;
}

}  // namespace

std::optional<RadialFit> FitRadialFloorModel(const std::vector<Eigen::Vector2d>& pixels,
                                             const std::vector<Eigen::Vector2d>& floor_m, LensTerms lens,
                                             int correction_order, const RadialFloorModel* start) {
  if (pixels.size() < static_cast<std::size_t>(kMinRadialPoints) || pixels.size() != floor_m.size()) {
    return std::nullopt;
  }
  if (correction_order > 0) {
    if (start && start->lens == lens && start->correction_order == 0) {
      return FitCorrection(pixels, floor_m, *start, correction_order);
    }
    const auto lens_fit = FitRadialFloorModel(pixels, floor_m, lens, 0, start);
    if (!lens_fit) return std::nullopt;
    RadialFit fit = FitCorrection(pixels, floor_m, lens_fit->model, correction_order);
    fit.converged = lens_fit->converged;
    return fit;
  }
  RadialFloorModel model;
  if (start) {
    model = *start;
  } else {
    model.normalization = PixelNormalization::FromPixels(pixels);
    model.centre_px = {model.normalization.cx_px, model.normalization.cy_px};
    std::vector<Eigen::Vector2d> normalized;
    for (const auto& p : pixels) normalized.push_back(model.normalization.Apply(p));
    const auto h = InitialHomography(normalized, floor_m);
    if (!h) return std::nullopt;
    model.floor_from_undistorted = *h;
  }
  model.lens = lens;
  model.correction_order = 0;
  model.correction.resize(0, 2);
  const Eigen::Vector2d prior_centre(model.normalization.cx_px, model.normalization.cy_px);

  // The centre is measured in pixels, the rest is of order 1: the solver sees the centre divided by
  // s so that Marquardt's damping treats all parameters alike.
  const double s = model.normalization.scale_px;
  const Eigen::Index parameters = model.ParameterCount();
  const Eigen::Index centre = parameters - 2;
  auto unscale = [s, centre](Eigen::VectorXd theta) {
    theta.segment<2>(centre) *= s;
    return theta;
  };
  const auto n = static_cast<Eigen::Index>(pixels.size());
  const ResidualJacobianFunction residuals = [&](const Eigen::VectorXd& scaled, Eigen::VectorXd* r,
                                                 Eigen::MatrixXd* jac) {
    RadialFloorModel m = model;
    m.SetParameters(unscale(scaled));
    r->resize(2 * n + 2);
    if (jac) jac->resize(2 * n + 2, parameters);
    Eigen::Matrix<double, 2, Eigen::Dynamic> point_jacobian;
    for (Eigen::Index i = 0; i < n; ++i) {
      r->segment<2>(2 * i) = m.Map(pixels[i], jac ? &point_jacobian : nullptr) - floor_m[i];
      if (jac) jac->middleRows<2>(2 * i) = point_jacobian;
    }
    // Weak prior on the distortion centre (see kCentrePriorM): without it the centre is
    // undetermined whenever the data show no distortion (no lens terms make it irrelevant).
    r->tail<2>() = kCentrePriorM * (m.centre_px - prior_centre) / s;
    if (jac) {
      CentrePriorRows(*jac, centre, s);
      jac->middleCols<2>(centre) *= s;  // d r / d (c / s) = s d r / d c
    }
  };
  Eigen::VectorXd initial = model.Parameters();
  initial.segment<2>(centre) /= s;
  // Converged when a step changes the cost by less than 1e-9 of itself: the RMS by 5e-10 relative,
  // far below a micrometre. Stricter stops crawl along the near-trade-off of the centre with the
  // tangential terms, which only the weak centre prior resolves.
  LevenbergMarquardtConfig solver;
  solver.relative_tolerance = 1e-9;
  solver.max_iterations = 2000;
  const LevenbergMarquardtResult solved = SolveLevenbergMarquardt(residuals, initial, solver);
  RadialFit fit;
  fit.model = model;
  fit.model.SetParameters(unscale(solved.parameters));
  fit.jacobian = solved.jacobian;
  fit.jacobian.middleCols<2>(centre) /= s;  // d r / d c = d r / d (c / s) / s
  fit.converged = solved.converged;
  fit.iterations = solved.iterations;
  fit.gradient_cosine = solved.gradient_cosine;
  return fit;
}

}  // namespace navcal::core
