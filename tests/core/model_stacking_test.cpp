// Stacking judged by a subset of the points, and which points of a table are inside the hull of the
// others (those model auto judges its blend by). Hand-made leave-one-out residuals with a known
// answer, and grids through a lens whose edges bow.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/calibration/floor_calibration.hpp"
#include "core/calibration/model_stacking.hpp"
#include "tests/core/synthetic_rig.hpp"

namespace navcal::core {
namespace {

// A fit whose leave-one-out residuals are (e, 0) per point.
ModelFit WithLoo(const std::vector<double>& e) {
  ModelFit fit;
  fit.supported = true;
  for (const double v : e) fit.loo_residuals_m.emplace_back(v, 0.0);
  return fit;
}

TEST(ModelStacking, LooRmsCountsOnlyTheJudgedPoints) {
  const ModelFit fit = WithLoo({3.0, 4.0, 100.0});
  EXPECT_DOUBLE_EQ(LooRms(fit, {true, true, false}), std::sqrt((9.0 + 16.0) / 2.0));
  EXPECT_DOUBLE_EQ(LooRms(fit), std::sqrt((9.0 + 16.0 + 1e4) / 3.0));
  EXPECT_EQ(LooRms(fit, {false, false, false}), 0.0);
}

// Model a is exact between the points and wrong at the two edge points (an extrapolation there);
// model b is wrong by 1 everywhere, in alternating directions. Judged by every point, b's smaller
// total wins most of the weight; judged by the inner points, a is exact and takes all of it.
TEST(ModelStacking, WeightsFollowTheJudgedPointsOnly) {
  const ModelFit a = WithLoo({5.0, 0.0, 0.0, 0.0, 0.0, 0.0, -5.0});
  const ModelFit b = WithLoo({1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0});
  const std::vector<const ModelFit*> models{&a, &b};
  const Eigen::VectorXd all = StackingWeights(models);
  EXPECT_LT(all[0], 0.5);
  EXPECT_NEAR(all.sum(), 1.0, 1e-12);
  const Eigen::VectorXd inside = StackingWeights(models, {false, true, true, true, true, true, false});
  EXPECT_NEAR(inside[0], 1.0, 1e-12);
  EXPECT_NEAR(inside[1], 0.0, 1e-12);
}

// A columns x rows grid over the floor area, through a barrel lens (k1 = -0.2): each edge row bows
// outward, so all of its points are vertices of the hull or within a pixel or two of it.
std::vector<ReferencePoint> Grid(int columns, int rows) {
  test::SyntheticRig rig;
  std::vector<ReferencePoint> points;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      const Eigen::Vector2d floor(0.2 + 1.8 * c / (columns - 1), 0.25 + 1.15 * r / (rows - 1));
      points.push_back({std::to_string(r) + ":" + std::to_string(c), rig.Project(floor), floor});
    }
  }
  return points;
}

bool OnTheEdge(const ReferencePoint& p, int columns, int rows) {
  const int r = std::stoi(p.id.substr(0, p.id.find(':')));
  const int c = std::stoi(p.id.substr(p.id.find(':') + 1));
  return r == 0 || c == 0 || r == rows - 1 || c == columns - 1;
}

TEST(ModelStacking, TheInnerPointsOfAGridAreInsideAndJudgeTheBlendWhenThereAreEnough) {
  FloorCalibrationConfig config;
  config.refits = 0;
  for (const auto& [columns, rows] : {std::pair{7, 5}, std::pair{6, 3}}) {
    const auto points = Grid(columns, rows);
    const FloorCalibrationResult result = CalibrateFloor(points, config);
    ASSERT_EQ(result.interior.size(), points.size());
    int inside = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      EXPECT_EQ(result.interior[i], !OnTheEdge(points[i], columns, rows))
          << columns << "x" << rows << " " << points[i].id;
      inside += result.interior[i];
    }
    // 7 x 5: 15 inner points, enough; the paper's 6 x 3: 4, so every point judges its blend.
    EXPECT_EQ(inside, (columns - 2) * (rows - 2));
    EXPECT_EQ(result.blend_judged_inside, inside >= kMinInteriorPoints);
    for (const auto* f : {&*result.radial, &result.chosen}) {
      EXPECT_GT(f->interior_loo_rms_m, 0.0) << f->model.Name();
    }
  }
}

}  // namespace
}  // namespace navcal::core
