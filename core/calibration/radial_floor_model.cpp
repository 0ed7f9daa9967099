#include "core/calibration/radial_floor_model.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>

#include "core/base/levenberg_marquardt.hpp"

namespace navcal::core {
namespace {

constexpr int kMinRadialPoints = 8;
// Moving the distortion centre by one normalisation scale (about half the image) costs as much
// as a 1 mm residual: negligible against real distortion data, enough to fix the centre when
// the image shows no distortion at all.
constexpr double kCentrePriorM = 0.001;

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

Eigen::Vector2d RadialFloorModel::Map(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d d = p - centre_px;
  const double r2 = d.squaredNorm() / (normalization.scale_px * normalization.scale_px);
  const Eigen::Vector2d u = p + d * (k1 * r2 + k2 * r2 * r2);
  const Eigen::Vector2d n = normalization.Apply(u);
  const Eigen::Vector3d h = floor_from_undistorted * Eigen::Vector3d(n.x(), n.y(), 1.0);
  return h.head<2>() / h.z();
}

Eigen::VectorXd RadialFloorModel::Parameters() const {
  Eigen::VectorXd theta(kParameterCount);
  const Eigen::Matrix3d& h = floor_from_undistorted;
  theta << h(0, 0), h(0, 1), h(0, 2), h(1, 0), h(1, 1), h(1, 2), h(2, 0), h(2, 1), k1, k2, centre_px.x(), centre_px.y();
  return theta;
}

void RadialFloorModel::SetParameters(const Eigen::VectorXd& t) {
  floor_from_undistorted << t[0], t[1], t[2], t[3], t[4], t[5], t[6], t[7], 1.0;
  k1 = t[8];
  k2 = t[9];
  centre_px = {t[10], t[11]};
}

std::optional<RadialFit> FitRadialFloorModel(const std::vector<Eigen::Vector2d>& pixels,
                                             const std::vector<Eigen::Vector2d>& floor_m) {
  if (pixels.size() < kMinRadialPoints || pixels.size() != floor_m.size()) return std::nullopt;
  RadialFloorModel model;
  model.normalization = PixelNormalization::FromPixels(pixels);
  model.centre_px = {model.normalization.cx_px, model.normalization.cy_px};
  std::vector<Eigen::Vector2d> normalized;
  for (const auto& p : pixels) normalized.push_back(model.normalization.Apply(p));
  const auto h = InitialHomography(normalized, floor_m);
  if (!h) return std::nullopt;
  model.floor_from_undistorted = *h;

  // The centre is measured in pixels, the rest is of order 1: scale the centre so that the
  // numerical Jacobian and the damping treat all parameters alike.
  const double s = model.normalization.scale_px;
  auto unscale = [s](Eigen::VectorXd theta) {
    theta.tail<2>() *= s;
    return theta;
  };
  const ResidualFunction residuals = [&](const Eigen::VectorXd& scaled) {
    RadialFloorModel m = model;
    m.SetParameters(unscale(scaled));
    const auto n = static_cast<Eigen::Index>(pixels.size());
    Eigen::VectorXd r(2 * n + 2);
    for (Eigen::Index i = 0; i < n; ++i) r.segment<2>(2 * i) = m.Map(pixels[i]) - floor_m[i];
    // Weak prior on the distortion centre (see kCentrePriorM): without it the centre is
    // undetermined whenever the data show no distortion (k1 = k2 = 0 makes it irrelevant).
    r.tail<2>() = kCentrePriorM * (m.centre_px - model.centre_px) / s;
    return r;
  };
  Eigen::VectorXd start = model.Parameters();
  start.tail<2>() /= s;
  const LevenbergMarquardtResult solved = SolveLevenbergMarquardt(residuals, start);
  RadialFit fit;
  fit.model = model;
  fit.model.SetParameters(unscale(solved.parameters));
  fit.jacobian = solved.jacobian;
  fit.jacobian.rightCols<2>() /= s;  // d r / d c = d r / d (c / s) / s
  fit.converged = solved.converged;
  return fit;
}

}  // namespace navcal::core
