// navcal calibrate --points TABLE.csv --out CALIB.yaml [--order auto|N] [--model poly|radial|auto] [--json R]
#include <iostream>

#include "core/base/atomic_file.hpp"
#include "core/base/csv.hpp"
#include "core/base/error.hpp"
#include "core/calibration/reference_table.hpp"
#include "tools/commands/command.hpp"
#include "tools/io/calibration_file.hpp"
#include "tools/report/calibration_report.hpp"

namespace navcal::tools {
namespace {

struct CalibrateOptions {
  std::string points, out, json, order = "auto", model = "auto", image_size;
  double outlier_k = core::FloorCalibrationConfig{}.outlier_k;
};

int ParseOrder(const std::string& text) {
  if (text == "auto") return 0;
  const auto value = core::ParseFiniteDouble(text);
  if (!value || *value != static_cast<int>(*value) || *value < core::kMinPolynomialOrder ||
      *value > core::kMaxPolynomialOrder) {
    throw core::InputError("--order: '" + text + "' is not auto or an order in 1..8");
  }
  return static_cast<int>(*value);
}

std::optional<Eigen::Vector2i> ParseImageSize(const std::string& text) {
  if (text.empty()) return std::nullopt;
  int w = 0, h = 0;
  char x = 0;
  if (std::sscanf(text.c_str(), "%d%c%d", &w, &x, &h) != 3 || x != 'x' || w <= 0 || h <= 0) {
    throw core::InputError("--image-size: '" + text + "' is not WIDTHxHEIGHT");
  }
  return Eigen::Vector2i(w, h);
}

int RunCalibrate(const CalibrateOptions& o) {
  core::FloorCalibrationConfig config;
  config.order = ParseOrder(o.order);
  config.model = core::ParseFloorModelChoice(o.model);
  if (config.order > 0 && config.model == core::FloorModelChoice::kAuto)
    config.model = core::FloorModelChoice::kPolynomial;
  if (config.order > 0 && config.model == core::FloorModelChoice::kRadial) {
    throw core::InputError("--order applies to --model poly only");
  }
  config.outlier_k = o.outlier_k;
  config.Validate();
  const auto image_size = ParseImageSize(o.image_size);
  const auto points = core::ReadReferenceTable(o.points);
  core::FloorCalibrationResult result;
  try {
    result = core::CalibrateFloor(points, config);
  } catch (const core::InputError& e) {
    throw core::InputError(o.points + ": " + e.what());
  }
  std::cout << CalibrationText(result, points);
  WriteCalibrationFile(o.out, MakeCalibrationFile(result, o.points, image_size));
  if (!o.json.empty())
    core::WriteFileAtomic(o.json, nlohmann::json(MakeCalibrationReport(result, points)).dump(2) + "\n");
  return 0;
}

}  // namespace

void AddCalibrateCommand(CLI::App& app, CommandRun* run) {
  auto options = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand("calibrate", Describe("calibrate"));
  cmd->add_option("--points", options->points, "reference table CSV: px,py,x_mm,y_mm[,id]")->required();
  cmd->add_option("--out", options->out, "calibration file to write (YAML)")->required();
  cmd->add_option("--order", options->order, "polynomial order 1..8, or auto (by leave-one-out error)");
  cmd->add_option("--model", options->model,
                  "poly, radial (radial, radial5, radial5+polyN) or auto (chosen by leave-one-out error)")
      ->check(CLI::IsMember({"poly", "radial", "auto"}));
  cmd->add_option("--json", options->json, "also write a JSON report");
  cmd->add_option("--outlier-k", options->outlier_k, "outlier limit in robust sigmas of the LOO residuals")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--image-size", options->image_size, "image size to store, WIDTHxHEIGHT (e.g. 640x480)");
  cmd->callback([options, run] { *run = [options] { return RunCalibrate(*options); }; });
}

}  // namespace navcal::tools
