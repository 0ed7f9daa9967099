// Model selection, supportability and outliers on reference tables that are not the paper's grid:
// scattered, dense, mixed and sparse tables, through a lens the radial model can follow and one
// with terms beyond it, scored on separate held-out points against their exact positions.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "core/base/error.hpp"
#include "core/calibration/floor_calibration.hpp"
#include "tests/core/synthetic_rig.hpp"

namespace navcal::core {
namespace {

// These tests judge the choice of model and the outliers, not the chosen model's error draws: its
// refits (40 Levenberg-Marquardt refits of every part, the larger share of the time on the dense
// tables) are left out.
FloorCalibrationConfig ChoiceOnly() {
  FloorCalibrationConfig config;
  config.refits = 0;
  return config;
}

using test::SyntheticRig;

constexpr double kPixelSigma = 0.1;                            // sub-pixel centroid noise of an averaged marker
constexpr double kTapeSigmaM = 5e-4;                           // tape / rangefinder noise of the reference positions
const Eigen::Vector2d kAreaLo(0.2, 0.25), kAreaHi(2.0, 1.40);  // the floor area the tables cover

// A lens the classic radial model follows closely (barrel distortion, slight tilt).
SyntheticRig RadialLens() {
  SyntheticRig rig;
  rig.k1 = -0.2;
  rig.tilt_rad = 0.02;
  return rig;
}

// A lens with terms the radial family cannot follow (an anamorphic stretch) besides k3,
// decentring and thin prism.
SyntheticRig BeyondRadialLens() {
  SyntheticRig rig;
  rig.k1 = -0.28;
  rig.k2 = 0.09;
  rig.k3 = -0.02;
  rig.p1 = 0.002;
  rig.p2 = -0.0015;
  rig.s1 = 0.004;
  rig.s3 = -0.003;
  rig.anamorphic = 0.06;
  rig.tilt_rad = 0.03;
  return rig;
}

Eigen::Vector2d Uniform(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return kAreaLo + (kAreaHi - kAreaLo).cwiseProduct(Eigen::Vector2d(u(rng), u(rng)));
}

std::vector<Eigen::Vector2d> Scattered(int n, std::mt19937_64& rng) {
  std::vector<Eigen::Vector2d> v;
  for (int i = 0; i < n; ++i) v.push_back(Uniform(rng));
  return v;
}

std::vector<Eigen::Vector2d> AreaGrid(int columns, int rows) {
  std::vector<Eigen::Vector2d> v;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      v.push_back(kAreaLo + (kAreaHi - kAreaLo).cwiseProduct(Eigen::Vector2d(c / (columns - 1.0), r / (rows - 1.0))));
    }
  }
  return v;
}

// A coarse grid, a scatter and a line along the diagonal, as a user who added points later might have.
std::vector<Eigen::Vector2d> Mixed(std::mt19937_64& rng) {
  std::vector<Eigen::Vector2d> v = AreaGrid(6, 3);
  for (const auto& p : Scattered(40, rng)) v.push_back(p);
  for (int i = 0; i < 15; ++i) v.push_back(kAreaLo + (kAreaHi - kAreaLo) * (0.05 + 0.9 * i / 14.0));
  return v;
}

Eigen::Vector2d Normal2(std::mt19937_64& rng) {
  // Box-Muller on the engine's raw output: the same numbers with every standard library.
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double r = std::sqrt(-2.0 * std::log(1.0 - u(rng))), a = 2.0 * M_PI * u(rng);
  return {r * std::cos(a), r * std::sin(a)};
}

std::vector<ReferencePoint> Observe(const SyntheticRig& rig, const std::vector<Eigen::Vector2d>& floor,
                                    std::mt19937_64& rng, double tape_sigma_m) {
  std::vector<ReferencePoint> points;
  for (std::size_t i = 0; i < floor.size(); ++i) {
    points.push_back({std::to_string(i + 1), rig.Project(floor[i]) + kPixelSigma * Normal2(rng),
                      floor[i] + tape_sigma_m * Normal2(rng)});
  }
  return points;
}

struct Scored {
  double chosen_m = 0.0;
  double best_m = 0.0;
  std::string chosen, best;
};

// Held-out error of every fitted model on 400 separate points inside the reference hull, seen with
// the same pixel noise, scored against their exact positions.
Scored HeldOut(const FloorCalibrationResult& result, const SyntheticRig& rig, std::mt19937_64& rng) {
  std::vector<ReferencePoint> held;
  while (held.size() < 400) {
    const Eigen::Vector2d p = Uniform(rng);
    const Eigen::Vector2d px = rig.Project(p) + kPixelSigma * Normal2(rng);
    if (InsideHull(result.hull_px, px, 0.0)) held.push_back({"h", px, p});
  }
  auto rms = [&](const FloorModel& m) {
    double sum = 0.0;
    for (const auto& h : held) sum += (m.Map(h.pixel_in_image) - h.point_in_floor_m).squaredNorm();
    return std::sqrt(sum / static_cast<double>(held.size()));
  };
  Scored s;
  s.chosen_m = rms(result.chosen.model);
  s.chosen = result.chosen.model.Name();
  s.best_m = s.chosen_m;
  s.best = s.chosen;
  std::vector<const ModelFit*> offered;
  for (const auto& f : result.orders) offered.push_back(&f);
  offered.push_back(&*result.radial);
  for (const auto& f : result.lens_models) offered.push_back(&f);
  for (const auto* f : offered) {
    if (!f->supported) continue;
    const double e = rms(f->model);
    if (e < s.best_m) {
      s.best_m = e;
      s.best = f->model.Name();
    }
  }
  return s;
}

struct Case {
  std::string name;
  std::function<std::vector<Eigen::Vector2d>(std::mt19937_64&)> table;
};

std::vector<Case> Tables() {
  return {
      {"scatter200", [](std::mt19937_64& rng) { return Scattered(200, rng); }},
      {"scatter60", [](std::mt19937_64& rng) { return Scattered(60, rng); }},
      {"dense50x40", [](std::mt19937_64&) { return AreaGrid(50, 40); }},
      {"grid12x9", [](std::mt19937_64&) { return AreaGrid(12, 9); }},
      {"mixed", [](std::mt19937_64& rng) { return Mixed(rng); }},
      {"sparse5x4", [](std::mt19937_64&) { return AreaGrid(5, 4); }},
      {"paper6x3", [](std::mt19937_64&) { return AreaGrid(6, 3); }},
  };
}

class TableAndLens : public ::testing::TestWithParam<std::tuple<int, bool>> {};

TEST_P(TableAndLens, ChosenModelIsWithin25PercentOfTheBestHeldOutAndCleanTablesKeepTheirPoints) {
  const Case c = Tables()[static_cast<std::size_t>(std::get<0>(GetParam()))];
  const bool beyond = std::get<1>(GetParam());
  const SyntheticRig rig = beyond ? BeyondRadialLens() : RadialLens();
  // Two seeds: each is one table and one held-out set; the 25% margin absorbs the LOO estimate's own
  // scatter (about 1 / sqrt(2 n) relative, 5% for 200 points, 17% for 18).
  for (int seed = 0; seed < 2; ++seed) {
    std::mt19937_64 rng(1000 + 17 * seed + std::get<0>(GetParam()));
    const auto points = Observe(rig, c.table(rng), rng, kTapeSigmaM);
    const FloorCalibrationResult result = CalibrateFloor(points, ChoiceOnly());
    const Scored s = HeldOut(result, rig, rng);
    if (std::getenv("NAVCAL_PRINT_MODELS")) {
      auto show = [](const ModelFit& f) {
        std::printf("    %-14s supported %d ill %d loo %.3f mm hull leverage %.3g eff %d  %s\n", f.model.Name().c_str(),
                    f.supported, f.ill_conditioned, 1e3 * f.loo_rms_m, f.hull_leverage, f.effective_parameters,
                    f.note.c_str());
      };
      for (const auto& f : result.orders) show(f);
      show(*result.radial);
      for (const auto& f : result.lens_models) show(f);
    }
    std::printf(
        "%-11s %-7s seed %d: %4zu points, chosen %-14s held-out %.3f mm, best %-14s %.3f mm, ratio %.2f, "
        "outliers %zu, model error %zu\n",
        c.name.c_str(), beyond ? "beyond" : "radial", seed, points.size(), s.chosen.c_str(), 1e3 * s.chosen_m,
        s.best.c_str(), 1e3 * s.best_m, s.chosen_m / s.best_m, result.outlier_ids.size(),
        result.model_error_ids.size());
    EXPECT_LE(s.chosen_m, 1.25 * s.best_m)
        << c.name << " seed " << seed << ": chosen " << s.chosen << ", best " << s.best;
    EXPECT_LE(static_cast<double>(result.outlier_ids.size()), 0.01 * static_cast<double>(points.size()))
        << c.name << " seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(Tables, TableAndLens,
                         ::testing::Combine(::testing::Range(0, static_cast<int>(Tables().size())), ::testing::Bool()),
                         [](const ::testing::TestParamInfo<std::tuple<int, bool>>& param) {
                           return Tables()[static_cast<std::size_t>(std::get<0>(param.param))].name +
                                  (std::get<1>(param.param) ? "_BeyondRadialLens" : "_RadialLens");
                         });

TEST(FloorSupportability, AScatterIsNoGridAndSupportsHighOrders) {
  // 200 points at random positions: the old rule merged their coordinates into "3 columns" and
  // refused orders >= 3. The design of a scatter determines every order the points can carry.
  std::mt19937_64 rng(7);
  const auto points = Observe(BeyondRadialLens(), Scattered(200, rng), rng, kTapeSigmaM);
  const FloorCalibrationResult result = CalibrateFloor(points, ChoiceOnly());
  for (const auto& f : result.orders) {
    EXPECT_EQ(f.note.find("columns"), std::string::npos) << "order " << f.order << ": " << f.note;
    EXPECT_EQ(f.note.find("rows"), std::string::npos) << "order " << f.order << ": " << f.note;
  }
  for (int order = 1; order <= 5; ++order) {
    EXPECT_TRUE(result.orders[order - 1].supported && !result.orders[order - 1].ill_conditioned)
        << "order " << order << ": " << result.orders[order - 1].note;
  }
  // Chosen: a model of order >= 3 or radial, or a blend (model auto) that rests on such models:
  // orders 1-2 carry no more than a few percent of its weight.
  const FloorModel& m = result.chosen.model;
  double low_orders = 0.0;
  for (std::size_t k = 0; k < m.parts.size(); ++k) {
    if (m.parts[k].kind == FloorModelKind::kPolynomial && m.parts[k].polynomial.order <= 2) low_orders += m.weights[k];
  }
  EXPECT_TRUE(result.chosen.kind == FloorModelKind::kRadial || result.chosen.order >= 3 ||
              (result.chosen.kind == FloorModelKind::kBlend && low_orders < 0.05))
      << m.Name() << ", weight on orders 1-2: " << low_orders;
}

TEST(FloorSupportability, ADenseGridSupportsEveryPolynomialOrder) {
  std::mt19937_64 rng(8);
  const auto points = Observe(BeyondRadialLens(), AreaGrid(50, 40), rng, kTapeSigmaM);
  FloorCalibrationConfig config = ChoiceOnly();
  config.model = FloorModelChoice::kPolynomial;
  const FloorCalibrationResult result = CalibrateFloor(points, config);
  for (const auto& f : result.orders) {
    EXPECT_TRUE(f.supported && !f.ill_conditioned) << "order " << f.order << ": " << f.note;
    // About 2 N / n inside a dense grid (45 terms / 2000 points at order 8).
    EXPECT_LT(f.hull_leverage, 0.1) << "order " << f.order;
  }
}

TEST(FloorSupportability, ThreeRowsAreExplainedOnlyWhereTheDesignFails) {
  std::mt19937_64 rng(9);
  const auto points = Observe(RadialLens(), AreaGrid(6, 3), rng, kTapeSigmaM);
  const FloorCalibrationResult result = CalibrateFloor(points, ChoiceOnly());
  for (const auto& f : result.orders) {
    const bool sound = f.supported && !f.ill_conditioned;
    EXPECT_EQ(f.note.find("3 rows") != std::string::npos, !sound && f.order >= 3 && f.order <= 4)
        << "order " << f.order << ": " << f.note;
    if (f.supported && f.order >= 3) {
      EXPECT_GT(f.hull_leverage, 10.0) << "order " << f.order;
    }
  }
  EXPECT_LT(result.orders[1].hull_leverage, 1.0) << "order 2 on three rows is determined";
}

TEST(FloorOutliers, ModelErrorAtTheEdgesIsReportedNotRemoved) {
  // A dense table through the lens the radial model cannot follow: the radial model misses the
  // edges, the best model does not; no point may be removed for the radial model's sake.
  std::mt19937_64 rng(10);
  const auto points = Observe(BeyondRadialLens(), AreaGrid(50, 40), rng, kTapeSigmaM);
  FloorCalibrationConfig config = ChoiceOnly();
  config.model = FloorModelChoice::kRadial;
  config.outlier_min_m = 0.0;  // judge by the statistics alone, without the 5 mm floor
  const FloorCalibrationResult result = CalibrateFloor(points, config);
  EXPECT_LE(result.outlier_ids.size(), points.size() / 100) << "judged against " << result.best_model;
  // The classic radial model leaves coherent edge error on this lens: reported as model error.
  const ModelFit& r = *result.radial;
  std::size_t missed = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (r.loo_residuals_m[i].norm() * std::sqrt(1.0 - r.leverage[i]) > result.outlier_limit_m) ++missed;
  }
  EXPECT_GT(missed, 0u) << "the lens must be one the classic radial model cannot follow";
}

TEST(FloorOutliers, TyposInADenseTableAreCaughtAndNothingElse) {
  std::mt19937_64 rng(11);
  auto points = Observe(BeyondRadialLens(), AreaGrid(50, 40), rng, kTapeSigmaM);
  // Three typos: 10 mm, 25 mm and 120 mm off, far above the 0.5 mm tape noise.
  points[101].point_in_floor_m.x() += 0.010;
  points[1234].point_in_floor_m.y() -= 0.025;
  points[1999].point_in_floor_m.x() += 0.120;
  const FloorCalibrationResult result = CalibrateFloor(points, ChoiceOnly());
  ASSERT_EQ(result.outlier_ids.size(), 3u) << "judged against " << result.best_model;
  EXPECT_TRUE(result.outlier[101]);
  EXPECT_TRUE(result.outlier[1234]);
  EXPECT_TRUE(result.outlier[1999]);
}

TEST(FloorOutliers, TheLimitGrowsWithTheNumberOfPoints) {
  // Family-wise: k = max(outlier_k, sqrt(2 ln(n / alpha))); with outlier_k small the n-term rules.
  std::mt19937_64 rng(12);
  FloorCalibrationConfig config = ChoiceOnly();
  config.outlier_k = 1.0;
  config.outlier_min_m = 0.0;
  config.model = FloorModelChoice::kPolynomial;
  const auto small = Observe(RadialLens(), AreaGrid(12, 9), rng, kTapeSigmaM);
  const auto large = Observe(RadialLens(), AreaGrid(50, 40), rng, kTapeSigmaM);
  const FloorCalibrationResult a = CalibrateFloor(small, config), b = CalibrateFloor(large, config);
  EXPECT_LE(a.outlier_ids.size(), small.size() / 100);
  EXPECT_LE(b.outlier_ids.size(), large.size() / 100);
}

TEST(FloorCalibrationConfig, ValidateNamesTheFieldAndValue) {
  FloorCalibrationConfig config;
  config.family_wise_alpha = 2.0;
  try {
    config.Validate();
    ADD_FAILURE() << "accepted alpha 2";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("family_wise_alpha = 2"), std::string::npos) << e.what();
  }
  config = {};
  config.max_hull_leverage = 0.0;
  EXPECT_THROW(config.Validate(), InputError);
  config = {};
  config.order = 3;
  config.model = FloorModelChoice::kRadial;
  EXPECT_THROW(config.Validate(), InputError);
  config = {};
  config.refits = 1;  // one refit has no spread
  EXPECT_THROW(config.Validate(), InputError);
  EXPECT_THROW(ParseFloorModelChoice("polynomial"), InputError);
  EXPECT_EQ(ParseFloorModelChoice("radial"), FloorModelChoice::kRadial);
  EXPECT_NO_THROW(FloorCalibrationConfig{}.Validate());
}

}  // namespace
}  // namespace navcal::core
