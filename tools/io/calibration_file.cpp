#include "tools/io/calibration_file.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/base/atomic_file.hpp"
#include "core/base/csv.hpp"
#include "core/base/error.hpp"
#include "core/base/input_limits.hpp"

namespace navcal::tools {
namespace {

constexpr int kFormatVersion = 1;
// The ranges of a calibration file's numbers (docs/reliability.md): floor millimetres and pixels
// as InputLimits; distortion coefficients of normalised radii; covariances of normalised terms; fit
// statistics, which a well-posed fit keeps far below these.
constexpr double kMm = core::InputLimits::kFloorMm;
constexpr double kPx = core::InputLimits::kPixel;
constexpr double kMaxDistortion = 1e3;
constexpr double kMaxCovariance = 1e15;
constexpr double kMaxConditionNumber = 1e300;
constexpr double kMaxCount = 1e9;

std::string NowUtc() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

void EmitVector(YAML::Emitter& out, const Eigen::VectorXd& v, double scale = 1.0) {
  out << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index i = 0; i < v.size(); ++i) out << v[i] * scale;
  out << YAML::EndSeq;
}

// Reading: every accessor names the file and the field in its error.
class Reader {
 public:
  Reader(YAML::Node root, std::string path) : root_(std::move(root)), path_(std::move(path)) {}
  YAML::Node Node(const std::string& key) const { return Node(key, root_); }
  YAML::Node Node(const std::string& key, const YAML::Node& base) const {
    if (!base.IsMap()) Fail(key, "expected a mapping");
    for (const auto& entry : base) {
      if (entry.first.IsScalar() && entry.first.Scalar() == key) return entry.second;
    }
    Fail(key, "missing");
  }
  /// A finite number within +-limit (or [0, limit] when `non_negative`).
  double Number(const std::string& key, const YAML::Node& parent, double limit, bool non_negative = false) const {
    return Checked(key, Node(key, parent), limit, non_negative);
  }
  double Number(const std::string& key, double limit) const { return Number(key, root_, limit); }
  /// A list of finite numbers within +-limit, of `length` entries unless it is -1.
  Eigen::VectorXd Numbers(const std::string& key, const YAML::Node& parent, double limit,
                          Eigen::Index length = -1) const {
    const YAML::Node n = Node(key, parent);
    if (!n.IsSequence()) Fail(key, "expected a list of numbers");
    if (length >= 0 && static_cast<Eigen::Index>(n.size()) != length)
      Fail(key, "expected " + std::to_string(length) + " numbers");
    Eigen::VectorXd v(static_cast<Eigen::Index>(n.size()));
    for (std::size_t i = 0; i < n.size(); ++i) v[static_cast<Eigen::Index>(i)] = Checked(key, n[i], limit, false);
    return v;
  }
  bool Has(const std::string& key, const YAML::Node& base) const {
    if (!base.IsMap()) return false;
    for (const auto& entry : base) {
      if (entry.first.IsScalar() && entry.first.Scalar() == key) return true;
    }
    return false;
  }
  std::string String(const std::string& key) const { return String(key, root_); }
  std::string String(const std::string& key, const YAML::Node& parent) const {
    const YAML::Node n = Node(key, parent);
    if (!n.IsScalar()) Fail(key, "expected a string");
    return n.Scalar();
  }
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw core::InputError(path_ + ": field '" + key + "': " + what);
  }

 private:
  double Checked(const std::string& key, const YAML::Node& n, double limit, bool non_negative) const {
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) Fail(key, "expected a number");
    if (v > limit || v < (non_negative ? 0.0 : -limit)) {
      std::ostringstream what;
      what << n.Scalar() << " is out of range [" << (non_negative ? 0.0 : -limit) << ", " << limit << "]";
      Fail(key, what.str());
    }
    return v;
  }

  YAML::Node root_;
  std::string path_;
};

}  // namespace

CalibrationFile MakeCalibrationFile(const core::FloorCalibrationResult& result, const std::string& source,
                                    std::optional<Eigen::Vector2i> image_size_px) {
  CalibrationFile c;
  c.model = result.chosen.model;
  c.hull_px = result.hull_px;
  c.image_size_px = image_size_px;
  c.source = source;
  c.created_utc = NowUtc();
  c.points = static_cast<int>(result.outlier.size());
  c.inliers = static_cast<int>(result.inliers);
  c.outliers = result.outlier_ids;
  c.fit_rms_mm = 1000.0 * result.chosen.fit_rms_m;
  c.loo_rms_mm = 1000.0 * result.chosen.loo_rms_m;
  c.condition_number = result.chosen.condition_number;
  return c;
}

namespace {

// The model's own keys after `model` and `order`: its normalisation, coefficients and
// uncertainty; a blend's parts, each a map of the same keys with its weight.
void EmitModelBody(YAML::Emitter& out, const core::FloorModel& m) {
  if (m.kind == core::FloorModelKind::kBlend) {
    out << YAML::Key << "blend" << YAML::Value << YAML::BeginSeq;
    for (std::size_t k = 0; k < m.parts.size(); ++k) {
      const core::FloorModel& part = m.parts[k];
      const bool poly = part.kind == core::FloorModelKind::kPolynomial;
      out << YAML::BeginMap << YAML::Key << "weight" << YAML::Value << m.weights[k];
      out << YAML::Key << "model" << YAML::Value << (poly ? "poly" : "radial");
      out << YAML::Key << "order" << YAML::Value << (poly ? part.polynomial.order : 0);
      EmitModelBody(out, part);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  } else {
    const bool poly = m.kind == core::FloorModelKind::kPolynomial;
    const core::PixelNormalization& n = poly ? m.polynomial.normalization : m.radial.normalization;
    out << YAML::Key << "normalization" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "cx_px" << YAML::Value << n.cx_px << YAML::Key << "cy_px" << YAML::Value << n.cy_px;
    out << YAML::Key << "scale_px" << YAML::Value << n.scale_px << YAML::EndMap;
    if (poly) {
      out << YAML::Key << "polynomial" << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "terms" << YAML::Value << YAML::Flow << core::PolynomialTermNames(m.polynomial.order);
      out << YAML::Key << "x_mm" << YAML::Value;
      EmitVector(out, m.polynomial.coefficients.col(0), 1000.0);
      out << YAML::Key << "y_mm" << YAML::Value;
      EmitVector(out, m.polynomial.coefficients.col(1), 1000.0);
      out << YAML::EndMap;
    } else {
      Eigen::Matrix3d h = m.radial.floor_from_undistorted;
      h.topRows<2>() *= 1000.0;
      out << YAML::Key << "radial" << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "floor_from_undistorted_mm" << YAML::Value;
      EmitVector(out, Eigen::Map<const Eigen::Matrix<double, 9, 1>>(Eigen::Matrix3d(h.transpose()).data()));
      out << YAML::Key << "k1" << YAML::Value << m.radial.k1 << YAML::Key << "k2" << YAML::Value << m.radial.k2;
      out << YAML::Key << "centre_px" << YAML::Value;
      EmitVector(out, m.radial.centre_px);
      if (m.radial.lens == core::LensTerms::kBrown5) {
        out << YAML::Key << "k3" << YAML::Value << m.radial.k3 << YAML::Key << "p1" << YAML::Value << m.radial.p1;
        out << YAML::Key << "p2" << YAML::Value << m.radial.p2;
      }
      if (m.radial.correction_order > 0) {
        out << YAML::Key << "correction_order" << YAML::Value << m.radial.correction_order;
        out << YAML::Key << "correction_x_mm" << YAML::Value;
        EmitVector(out, m.radial.correction.col(0), 1000.0);
        out << YAML::Key << "correction_y_mm" << YAML::Value;
        EmitVector(out, m.radial.correction.col(1), 1000.0);
      }
      out << YAML::EndMap;
    }
  }
  out << YAML::Key << "uncertainty" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "sigma_mm" << YAML::Value << 1000.0 * m.sigma_m;
  out << YAML::Key << "unscaled_covariance" << YAML::Value << YAML::BeginSeq;
  for (Eigen::Index r = 0; r < m.unscaled_covariance.rows(); ++r)
    EmitVector(out, m.unscaled_covariance.row(r).transpose());
  out << YAML::EndSeq;
  if (m.refit_deltas.rows() > 0) {
    out << YAML::Key << "refit_deltas" << YAML::Value << YAML::BeginSeq;
    for (Eigen::Index r = 0; r < m.refit_deltas.rows(); ++r) EmitVector(out, m.refit_deltas.row(r).transpose());
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
}

std::string ModelWord(core::FloorModelKind kind) {
  switch (kind) {
    case core::FloorModelKind::kPolynomial:
      return "poly";
    case core::FloorModelKind::kRadial:
      return "radial";
    case core::FloorModelKind::kBlend:
      break;
  }
  return "blend";
}

}  // namespace

void WriteCalibrationFile(const std::string& path, const CalibrationFile& c) {
  const core::FloorModel& m = c.model;
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("navcal floor calibration: pixel -> floor millimetres (docs/calibration.md)");
  out << YAML::BeginMap;
  out << YAML::Key << "navcal_calibration" << YAML::Value << kFormatVersion;
  out << YAML::Key << "model" << YAML::Value << ModelWord(m.kind);
  out << YAML::Key << "order" << YAML::Value << (m.kind == core::FloorModelKind::kPolynomial ? m.polynomial.order : 0);
  out << YAML::Key << "created_utc" << YAML::Value << c.created_utc;
  out << YAML::Key << "source" << YAML::Value << c.source;
  out << YAML::Key << "image_size_px" << YAML::Value;
  if (c.image_size_px) {
    out << YAML::Flow << YAML::BeginSeq << c.image_size_px->x() << c.image_size_px->y() << YAML::EndSeq;
  } else {
    out << YAML::Null;
  }
  EmitModelBody(out, m);
  out << YAML::Key << "hull_px" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : c.hull_px) EmitVector(out, p);
  out << YAML::EndSeq;
  out << YAML::Key << "statistics" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "points" << YAML::Value << c.points << YAML::Key << "inliers" << YAML::Value << c.inliers;
  out << YAML::Key << "outliers" << YAML::Value << YAML::Flow << c.outliers;
  out << YAML::Key << "fit_rms_mm" << YAML::Value << c.fit_rms_mm;
  out << YAML::Key << "loo_rms_mm" << YAML::Value << c.loo_rms_mm;
  out << YAML::Key << "condition_number" << YAML::Value << c.condition_number;
  out << YAML::EndMap << YAML::EndMap;
  core::WriteFileAtomic(path, std::string(out.c_str()) + "\n");
}

CalibrationFile ReadCalibrationFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw core::InputError(path + ": no such calibration file");
  return ParseCalibrationFile(core::ReadTextFile(path), path);
}

namespace {

// A model's keys in `node` (the file's root, or one part of a blend): model, order and the model's
// own (EmitModelBody). A blend's parts are poly or radial, with weights >= 0 summing to 1.
core::FloorModel ParseModel(const Reader& r, const YAML::Node& node, bool allow_blend) {
  core::FloorModel m;
  const std::string model = r.String("model", node);
  const YAML::Node unc = r.Node("uncertainty", node);
  m.sigma_m = r.Number("sigma_mm", unc, kMm, true) / 1000.0;
  if (model == "blend") {
    if (!allow_blend) r.Fail("blend", "a blend's part must be poly or radial");
    m.kind = core::FloorModelKind::kBlend;
    const YAML::Node parts = r.Node("blend", node);
    if (!parts.IsSequence() || parts.size() < 2 || parts.size() > 64)
      r.Fail("blend", "expected a list of 2..64 models");
    double total = 0.0;
    for (std::size_t k = 0; k < parts.size(); ++k) {
      if (!parts[k].IsMap()) r.Fail("blend", "expected a list of models");
      m.weights.push_back(r.Number("weight", parts[k], 1.0, true));
      total += m.weights.back();
      m.parts.push_back(ParseModel(r, parts[k], false));
    }
    // To 1e-6 (weights written to six digits), then made to sum to 1 exactly.
    if (std::abs(total - 1.0) > 1e-6) r.Fail("blend", "the weights must sum to 1");
    for (double& w : m.weights) w /= total;
    return m;
  }
  const YAML::Node norm = r.Node("normalization", node);
  core::PixelNormalization n{r.Number("cx_px", norm, kPx), r.Number("cy_px", norm, kPx),
                             r.Number("scale_px", norm, kPx)};
  if (n.scale_px <= 0.0) r.Fail("normalization.scale_px", "must be positive");
  if (model == "poly") {
    const double order = r.Number("order", node, kMaxCount);
    if (order < core::kMinPolynomialOrder || order > core::kMaxPolynomialOrder || order != std::floor(order)) {
      r.Fail("order", "must be an integer in 1..8");
    }
    m.kind = core::FloorModelKind::kPolynomial;
    m.polynomial.order = static_cast<int>(order);
    m.polynomial.normalization = n;
    const Eigen::Index terms = core::PolynomialTermCount(m.polynomial.order);
    const YAML::Node p = r.Node("polynomial", node);
    m.polynomial.coefficients.resize(terms, 2);
    m.polynomial.coefficients.col(0) = r.Numbers("x_mm", p, kMm, terms) / 1000.0;
    m.polynomial.coefficients.col(1) = r.Numbers("y_mm", p, kMm, terms) / 1000.0;
  } else if (model == "radial") {
    m.kind = core::FloorModelKind::kRadial;
    const YAML::Node p = r.Node("radial", node);
    const Eigen::VectorXd h = r.Numbers("floor_from_undistorted_mm", p, kMm, 9);
    m.radial.normalization = n;
    m.radial.floor_from_undistorted = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(h.data());
    m.radial.floor_from_undistorted.topRows<2>() /= 1000.0;
    m.radial.k1 = r.Number("k1", p, kMaxDistortion);
    m.radial.k2 = r.Number("k2", p, kMaxDistortion);
    m.radial.centre_px = r.Numbers("centre_px", p, kPx, 2);
    if (r.Has("k3", p)) {  // radial5: Brown-Conrady k3 and tangential p1, p2
      m.radial.lens = core::LensTerms::kBrown5;
      m.radial.k3 = r.Number("k3", p, kMaxDistortion);
      m.radial.p1 = r.Number("p1", p, kMaxDistortion);
      m.radial.p2 = r.Number("p2", p, kMaxDistortion);
    }
    if (r.Has("correction_order", p)) {
      const double q = r.Number("correction_order", p, core::kMaxCorrectionOrder);
      if (q < 2 || q > core::kMaxCorrectionOrder || q != std::floor(q)) {
        r.Fail("radial.correction_order", "must be an integer in 2.." + std::to_string(core::kMaxCorrectionOrder));
      }
      m.radial.correction_order = static_cast<int>(q);
      const Eigen::Index terms = m.radial.CorrectionTermCount();
      m.radial.correction.resize(terms, 2);
      m.radial.correction.col(0) = r.Numbers("correction_x_mm", p, kMm, terms) / 1000.0;
      m.radial.correction.col(1) = r.Numbers("correction_y_mm", p, kMm, terms) / 1000.0;
    }
  } else {
    r.Fail("model", "'" + model + "' is not poly, radial or blend");
  }
  const YAML::Node cov = r.Node("unscaled_covariance", unc);
  if (!cov.IsSequence()) r.Fail("uncertainty.unscaled_covariance", "expected a list of rows");
  const auto size = static_cast<Eigen::Index>(cov.size());
  const Eigen::Index expected = m.kind == core::FloorModelKind::kPolynomial
                                    ? core::PolynomialTermCount(m.polynomial.order)
                                    : m.radial.ParameterCount();
  if (size != 0 && size != expected) r.Fail("uncertainty.unscaled_covariance", "wrong size");
  m.unscaled_covariance.resize(size, size);
  for (Eigen::Index i = 0; i < size; ++i) {
    YAML::Node wrap;
    wrap["row"] = cov[static_cast<std::size_t>(i)];
    m.unscaled_covariance.row(i) = r.Numbers("row", wrap, kMaxCovariance, size).transpose();
  }
  if (r.Has("refit_deltas", unc)) {  // files from before refits were stored lack it
    const YAML::Node refits = r.Node("refit_deltas", unc);
    if (!refits.IsSequence() || refits.size() > 10000) r.Fail("uncertainty.refit_deltas", "expected a list of rows");
    const Eigen::Index params = m.ParameterCount();
    m.refit_deltas.resize(static_cast<Eigen::Index>(refits.size()), params);
    for (std::size_t i = 0; i < refits.size(); ++i) {
      YAML::Node wrap;
      wrap["refit_deltas"] = refits[i];
      m.refit_deltas.row(static_cast<Eigen::Index>(i)) = r.Numbers("refit_deltas", wrap, kPx, params).transpose();
    }
  }
  return m;
}

}  // namespace

CalibrationFile ParseCalibrationFile(const std::string& text, const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw core::InputError(path + ":" + std::to_string(e.mark.line + 1) +
                           ": not a calibration file (YAML syntax error)");
  }
  if (!root.IsMap()) throw core::InputError(path + ": not a navcal calibration file");
  const Reader r(root, path);
  if (r.Number("navcal_calibration", kMaxCount) != kFormatVersion)
    r.Fail("navcal_calibration", "unknown format version");
  CalibrationFile c;
  c.model = ParseModel(r, root, true);
  const YAML::Node hull = r.Node("hull_px");
  if (!hull.IsSequence()) r.Fail("hull_px", "expected a list of [x, y] points");
  for (std::size_t i = 0; i < hull.size(); ++i) {
    YAML::Node wrap;
    wrap["hull_px"] = hull[i];
    const Eigen::VectorXd v = r.Numbers("hull_px", wrap, kPx, 2);
    c.hull_px.emplace_back(v[0], v[1]);
  }
  const YAML::Node size_node = r.Node("image_size_px");
  if (size_node.IsSequence()) {
    const Eigen::VectorXd v = r.Numbers("image_size_px", root, kPx, 2);
    c.image_size_px = Eigen::Vector2i(static_cast<int>(v[0]), static_cast<int>(v[1]));
  }
  c.source = r.String("source");
  c.created_utc = r.String("created_utc");
  const YAML::Node stats = r.Node("statistics");
  c.points = static_cast<int>(r.Number("points", stats, kMaxCount, true));
  c.inliers = static_cast<int>(r.Number("inliers", stats, kMaxCount, true));
  c.fit_rms_mm = r.Number("fit_rms_mm", stats, kMm, true);
  c.loo_rms_mm = r.Number("loo_rms_mm", stats, kMm, true);
  c.condition_number = r.Number("condition_number", stats, kMaxConditionNumber, true);
  return c;
}

}  // namespace navcal::tools
