// navcal's floor model on a real lens, against OpenCV's full multi-view calibration: the corners of
// OpenCV's 13 sample chessboard photographs (tests/fixtures/opencv_chessboard_corners.csv, written
// by tests/fixtures/make_chessboard_fixture.cpp), split per view into fit and held-out corners
// like the squares of the board. Protocol and figures: docs/calibration.md, "Real lens: OpenCV's
// sample chessboard".
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "core/base/csv.hpp"
#include "core/calibration/floor_calibration.hpp"

namespace navcal::core {
namespace {

const cv::Size kImageSize(640, 480);  // every sample photograph is 640 x 480

struct Corner {
  int row = 0;
  int col = 0;
  Eigen::Vector2d pixel_in_image;
  Eigen::Vector2d point_in_board_mm;
};

struct View {
  std::string image;
  std::vector<Corner> fit;       // (row + col) even: the white squares of a checkerboard over the corners
  std::vector<Corner> held_out;  // (row + col) odd
};

std::vector<View> ReadFixture() {
  const CsvTable table =
      CsvTable::Read(std::string(NAVCAL_SOURCE_DIR) + "/tests/fixtures/opencv_chessboard_corners.csv");
  const std::size_t view = table.RequireColumn("view"), image = table.RequireColumn("image"),
                    row = table.RequireColumn("row"), col = table.RequireColumn("col"), px = table.RequireColumn("px"),
                    py = table.RequireColumn("py"), bx = table.RequireColumn("board_x_mm"),
                    by = table.RequireColumn("board_y_mm");
  std::map<std::int64_t, View> views;
  for (std::size_t i = 0; i < table.rows(); ++i) {
    Corner c;
    c.row = static_cast<int>(table.Integer(i, row, 0, 100));
    c.col = static_cast<int>(table.Integer(i, col, 0, 100));
    c.pixel_in_image = {table.Number(i, px), table.Number(i, py)};
    c.point_in_board_mm = {table.Number(i, bx), table.Number(i, by)};
    View& v = views[table.Integer(i, view, 1, 1000)];
    v.image = table.Field(i, image);
    ((c.row + c.col) % 2 == 0 ? v.fit : v.held_out).push_back(c);
  }
  std::vector<View> out;
  for (auto& [index, v] : views) out.push_back(std::move(v));
  return out;
}

struct NavcalHeldOut {
  std::string chosen;                                // the model CalibrateFloor chose
  std::vector<double> errors_mm;                     // its held-out errors
  std::map<std::string, std::vector<double>> every;  // every supported model's held-out errors, by name
};

// navcal: the calibrate command's entry (model auto, default config) on the fit corners of one
// view; the chosen model (and, for the record, every other fitted one) scored on the held-out corners.
NavcalHeldOut NavcalHeldOutErrors(const View& view) {
  std::vector<ReferencePoint> points;
  for (const Corner& c : view.fit) {
    points.push_back(
        {std::to_string(c.row) + ":" + std::to_string(c.col), c.pixel_in_image, c.point_in_board_mm / 1000.0});
  }
  const FloorCalibrationResult result = CalibrateFloor(points, FloorCalibrationConfig{});
  auto errors = [&view](const FloorModel& model) {
    std::vector<double> e;
    for (const Corner& c : view.held_out)
      e.push_back((1000.0 * model.Map(c.pixel_in_image) - c.point_in_board_mm).norm());
    return e;
  };
  NavcalHeldOut out;
  out.chosen = result.chosen.model.Name();
  out.errors_mm = errors(result.chosen.model);
  std::vector<const ModelFit*> fitted;
  for (const auto& f : result.orders) fitted.push_back(&f);
  fitted.push_back(&*result.radial);
  for (const auto& f : result.lens_models) fitted.push_back(&f);
  for (const ModelFit* f : fitted) {
    if (f->supported) out.every[f->model.Name()] = errors(f->model);
  }
  for (std::size_t k = 0; k < result.chosen.model.parts.size(); ++k) {
    char part[64];
    std::snprintf(part, sizeof part, "%s%s %.2f", k == 0 ? " (" : ", ", result.chosen.model.parts[k].Name().c_str(),
                  result.chosen.model.weights[k]);
    out.chosen += part;
  }
  if (!result.chosen.model.parts.empty()) out.chosen += ")";
  return out;
}

struct OpenCvBaseline {
  std::vector<std::vector<double>> errors_mm;  // per view, held-out corners
  double reprojection_rms_px = 0.0;            // of the fit corners
  double worst_round_trip_px = 0.0;            // |project(board point found) - held-out pixel|
};

// OpenCV: cv::calibrateCamera (default flags: fx, fy, cx, cy, k1, k2, p1, p2, k3) on the fit corners
// of all views; a held-out pixel is undistorted and its ray cut with the board plane of its view's
// pose (rvec, tvec from the same calibration).
OpenCvBaseline OpenCvHeldOutErrors(const std::vector<View>& views) {
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  for (const View& v : views) {
    object_points.emplace_back();
    image_points.emplace_back();
    for (const Corner& c : v.fit) {
      object_points.back().emplace_back(static_cast<float>(c.point_in_board_mm.x()),
                                        static_cast<float>(c.point_in_board_mm.y()), 0.0F);
      image_points.back().emplace_back(static_cast<float>(c.pixel_in_image.x()),
                                       static_cast<float>(c.pixel_in_image.y()));
    }
  }
  cv::Mat camera, distortion;
  std::vector<cv::Mat> rvecs, tvecs;
  OpenCvBaseline baseline;
  baseline.reprojection_rms_px =
      cv::calibrateCamera(object_points, image_points, kImageSize, camera, distortion, rvecs, tvecs);
  for (std::size_t i = 0; i < views.size(); ++i) {
    std::vector<cv::Point2d> pixels, normalized;
    for (const Corner& c : views[i].held_out) pixels.emplace_back(c.pixel_in_image.x(), c.pixel_in_image.y());
    // Iterated to convergence (the default stops after 5 iterations, short of it at the corners of
    // this lens); the round trip below checks the inversion.
    cv::undistortPoints(pixels, normalized, camera, distortion, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-10));
    cv::Matx33d r;
    cv::Rodrigues(rvecs[i], r);
    const cv::Vec3d t(tvecs[i].at<double>(0), tvecs[i].at<double>(1), tvecs[i].at<double>(2));
    const cv::Vec3d normal(r(0, 2), r(1, 2), r(2, 2));  // board z axis in the camera frame
    std::vector<cv::Point3d> found;
    baseline.errors_mm.emplace_back();
    for (std::size_t k = 0; k < pixels.size(); ++k) {
      const cv::Vec3d ray(normalized[k].x, normalized[k].y, 1.0);
      const cv::Vec3d point_in_camera = ray * (normal.dot(t) / normal.dot(ray));
      const cv::Vec3d point_in_board = r.t() * (point_in_camera - t);
      found.emplace_back(point_in_board[0], point_in_board[1], 0.0);
      const Eigen::Vector2d board(point_in_board[0], point_in_board[1]);
      baseline.errors_mm.back().push_back((board - views[i].held_out[k].point_in_board_mm).norm());
    }
    std::vector<cv::Point2d> reprojected;
    cv::projectPoints(found, rvecs[i], tvecs[i], camera, distortion, reprojected);
    for (std::size_t k = 0; k < pixels.size(); ++k) {
      baseline.worst_round_trip_px = std::max(baseline.worst_round_trip_px, cv::norm(reprojected[k] - pixels[k]));
    }
  }
  return baseline;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Max(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

void Append(std::vector<double>& to, const std::vector<double>& from) { to.insert(to.end(), from.begin(), from.end()); }

// Issue 18 asks for navcal's single-view held-out error at most 0.8 x that of OpenCV's 13-view
// calibration (pooled medians). Measured: 0.742 with the stacked blend that model auto chooses,
// judged by the fit corners inside the hull of the others (0.825 judged by every corner, 0.950 with
// the single model chosen by leave-one-out; docs/calibration.md gives the table). This limit
// guards what is reached. The fixture is fixed, so the ratio moves only with the solvers' rounding
// across compilers and OpenCV builds (far below 0.01) and with a blend weight that lies within
// rounding of kMinBlendWeight flipping a part in or out (one view's median moves by a few
// micrometres, the pooled median by less than 0.01): 0.76 absorbs both and fails on any real
// regression.
constexpr double kRatioLimit = 0.76;
constexpr double kIssueBar = 0.8;

TEST(RealLensCalibration, SingleViewHeldOutErrorAgainstOpenCvMultiView) {
  const std::vector<View> views = ReadFixture();
  ASSERT_EQ(views.size(), 13U);
  for (const View& v : views) {
    ASSERT_EQ(v.fit.size(), 27U) << v.image;
    ASSERT_EQ(v.held_out.size(), 27U) << v.image;
  }
  const OpenCvBaseline opencv = OpenCvHeldOutErrors(views);
  // The baseline's inversion is exact: its board points project back onto the held-out pixels.
  EXPECT_LT(opencv.worst_round_trip_px, 1e-6);

  std::vector<double> navcal_all, opencv_all, view_ratios, hindsight_all;
  std::map<std::string, std::vector<double>> every_all;
  std::map<std::string, int> every_views;
  const bool print = std::getenv("NAVCAL_PRINT_MODELS") != nullptr;
  if (print) {
    std::printf("OpenCV calibrateCamera on the fit corners of %zu views: reprojection RMS %.3f px\n", views.size(),
                opencv.reprojection_rms_px);
    std::printf("%-10s %11s %11s %11s %11s %7s   %s\n", "view", "navcal med", "navcal max", "opencv med", "opencv max",
                "ratio", "navcal model");
  }
  for (std::size_t i = 0; i < views.size(); ++i) {
    const NavcalHeldOut navcal = NavcalHeldOutErrors(views[i]);
    const std::vector<double>& baseline = opencv.errors_mm[i];
    Append(navcal_all, navcal.errors_mm);
    Append(opencv_all, baseline);
    for (const auto& [name, e] : navcal.every) {
      Append(every_all[name], e);
      ++every_views[name];
    }
    const auto best_here = std::min_element(navcal.every.begin(), navcal.every.end(), [](const auto& a, const auto& b) {
      return Median(a.second) < Median(b.second);
    });
    Append(hindsight_all, best_here->second);
    view_ratios.push_back(Median(navcal.errors_mm) / Median(baseline));
    if (print) {
      std::printf("%-10s %11.3f %11.3f %11.3f %11.3f %7.2f   %s\n", views[i].image.c_str(), Median(navcal.errors_mm),
                  Max(navcal.errors_mm), Median(baseline), Max(baseline), view_ratios.back(), navcal.chosen.c_str());
    }
  }
  const double ratio = Median(navcal_all) / Median(opencv_all);
  if (print) {
    std::printf("%-10s %11.3f %11.3f %11.3f %11.3f %7.3f\n", "pooled", Median(navcal_all), Max(navcal_all),
                Median(opencv_all), Max(opencv_all), ratio);
    std::printf("median over views of the per-view ratio: %.3f\n", Median(view_ratios));
    std::printf("every model, used on every view alike (not a protocol result: chosen with hindsight):\n");
    for (const auto& [name, e] : every_all) {
      if (every_views[name] != static_cast<int>(views.size())) continue;  // not fitted on every view
      std::printf("  %-14s pooled median %.4f mm, ratio %.3f\n", name.c_str(), Median(e),
                  Median(e) / Median(opencv_all));
    }
    std::printf("the best model of each view (hindsight): pooled median %.4f mm, ratio %.3f\n", Median(hindsight_all),
                Median(hindsight_all) / Median(opencv_all));
  }
  RecordProperty("navcal_median_mm", std::to_string(Median(navcal_all)));
  RecordProperty("opencv_median_mm", std::to_string(Median(opencv_all)));
  RecordProperty("ratio_of_pooled_medians", std::to_string(ratio));
  RecordProperty("issue_bar", std::to_string(kIssueBar));
  EXPECT_LE(ratio, kRatioLimit) << "navcal " << Median(navcal_all) << " mm, OpenCV " << Median(opencv_all) << " mm";
}

}  // namespace
}  // namespace navcal::core
