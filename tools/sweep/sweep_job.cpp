#include "tools/sweep/sweep_job.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include "core/base/error.hpp"
#include "core/calibration/floor_calibration.hpp"
#include "sim/camera/camera.hpp"
#include "sim/camera/static_render_file.hpp"
#include "sim/scenario/experiment.hpp"
#include "tools/pipeline/simulation_run.hpp"
#include "tools/report/calibration_report.hpp"

namespace navcal::tools {
namespace {

using Clock = std::chrono::steady_clock;

nlohmann::json Figure(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// RMS distance of the chosen model's mapped control pixels to their exact and measured positions, mm.
void ControlFigures(const core::ModelFit& chosen, const std::vector<sim::PointObservation>& control,
                    nlohmann::json& metrics) {
  double truth = 0.0, measured = 0.0;
  for (const auto& c : control) {
    const Eigen::Vector2d mapped = chosen.model.Map(c.pixel_in_image);
    truth += (mapped - c.true_in_floor_m).squaredNorm();
    measured += (mapped - c.measured_in_floor_m).squaredNorm();
  }
  const double n = static_cast<double>(control.size());
  metrics["control_rms_truth_mm"] = control.empty() ? nullptr : Figure(1000.0 * std::sqrt(truth / n));
  metrics["control_rms_mm"] = control.empty() ? nullptr : Figure(1000.0 * std::sqrt(measured / n));
}

void ChosenFigures(const nlohmann::json& row, nlohmann::json& metrics) {
  metrics["chosen_model"] = row.value("model", nlohmann::json(nullptr));
  metrics["chosen_order"] = row.value("order", nlohmann::json(nullptr));
  metrics["loo_rms_mm"] = row.value("loo_rms_mm", nlohmann::json(nullptr));
  metrics["fit_rms_mm"] = row.value("fit_rms_mm", nlohmann::json(nullptr));
}

void NoFit(nlohmann::json& metrics) {
  for (const char* key :
       {"chosen_model", "chosen_order", "loo_rms_mm", "fit_rms_mm", "control_rms_truth_mm", "control_rms_mm"})
    metrics[key] = nullptr;
}

void DetectionFigures(std::int64_t frames, std::int64_t led_frames, std::int64_t false_markers,
                      nlohmann::json& metrics) {
  metrics["frames"] = frames;
  metrics["detection_rate"] =
      frames > 0 ? nlohmann::json(static_cast<double>(led_frames) / static_cast<double>(frames)) : nullptr;
  metrics["false_markers"] = false_markers;
}

// The static render depends on the camera, scene and sensor sections and the seed only (and,
// to be safe, the robot's: its body is copied into the scene). Jobs that differ in nothing else
// (the same replicate, the same values of such axes) share it.
bool AffectsStaticRender(const std::string& path) {
  for (const char* section : {"camera.", "scene.", "sensor.", "robot."})
    if (path.rfind(section, 0) == 0) return true;
  return false;
}

// DIR/cache/static-rR-V1-V2...bin when another job of the sweep shares this job's static
// render, else nothing (a render nobody reuses is not worth its 6 MB).
std::optional<std::string> StaticRenderCacheFile(const SweepSpec& spec, const SweepJob& job,
                                                 const std::string& out_dir) {
  std::string name = "static-r" + std::to_string(job.replicate);
  bool shared = false;
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    if (AffectsStaticRender(spec.axes[a].path)) {
      name += "-" + std::to_string(job.value_index[a]);
    } else if (spec.axes[a].values.size() > 1) {
      shared = true;
    }
  }
  if (!shared) return std::nullopt;
  return (std::filesystem::path(out_dir) / "cache" / (name + ".bin")).string();
}

// The camera of a calibration job, from the sweep's cache when another job rendered it already.
std::unique_ptr<sim::SimulatedCamera> CalibrationCamera(const sim::Scenario& s,
                                                        const std::optional<std::string>& cache_file) {
  if (cache_file) {
    if (const auto rendered = sim::ReadStaticRender(*cache_file))
      return std::make_unique<sim::SimulatedCamera>(s.camera, s.scene, s.sensor, s.seed, *rendered);
  }
  auto camera = std::make_unique<sim::SimulatedCamera>(s.camera, s.scene, s.sensor, s.seed);
  if (cache_file) {
    try {
      std::filesystem::create_directories(std::filesystem::path(*cache_file).parent_path());
      sim::WriteStaticRender(*cache_file, camera->static_render());
    } catch (const std::exception&) {
      // The cache only saves time: a job that cannot write it renders, as every job could.
    }
  }
  return camera;
}

// The calibration procedure and the fit, as `navcal run` does them (the same camera seed).
void RunCalibrationJob(const sim::Scenario& s, const std::optional<std::string>& cache_file, nlohmann::json& result) {
  const std::unique_ptr<sim::SimulatedCamera> camera = CalibrationCamera(s, cache_file);
  const sim::CalibrationSession session = sim::RunCalibrationSession(s, *camera);
  nlohmann::json& metrics = result["metrics"];
  metrics["reference_points"] = session.reference.size();
  metrics["control_points"] = session.control.size();
  metrics["missing_points"] = session.missing.size();
  DetectionFigures(session.frames, session.led_frames, session.false_markers, metrics);
  result["timing"]["simulated_s"] = session.simulated_s;
  std::vector<core::ReferencePoint> reference;
  for (const auto& p : session.reference) reference.push_back({p.id, p.pixel_in_image, p.measured_in_floor_m});
  core::FloorCalibrationConfig config;
  config.model = core::ParseFloorModelChoice(s.calibration.model);
  config.order = s.calibration.order;
  try {
    const core::FloorCalibrationResult fit = core::CalibrateFloor(reference, config);
    ChosenFigures(ModelFitJson(fit.chosen), metrics);
    ControlFigures(fit.chosen, session.control, metrics);
  } catch (const core::InputError& e) {
    NoFit(metrics);
    result["status"] = "failed";
    result["note"] = std::string("calibration: ") + e.what();
  }
}

// The whole experiment through RunExperiment; its report gives every figure.
void RunDriftJob(const sim::Scenario& s, const std::string& work, nlohmann::json& result) {
  nlohmann::json& metrics = result["metrics"];
  nlohmann::json report;
  try {
    report = RunExperiment(s, work, false);
  } catch (const core::InputError& e) {
    std::filesystem::remove_all(work);
    NoFit(metrics);
    for (const char* key : {"drift_rate_mm_per_m", "drift_truth_mm_per_m", "drift_error_mm_per_m"})
      metrics[key] = nullptr;
    result["status"] = "failed";
    result["note"] = e.what();
    return;
  }
  std::filesystem::remove_all(work);
  const nlohmann::json& calibration = report["calibration"];
  ChosenFigures(calibration["chosen"], metrics);
  metrics["control_rms_truth_mm"] = calibration["chosen"].value("control_rms_truth_mm", nlohmann::json(nullptr));
  metrics["control_rms_mm"] = calibration["chosen"].value("control_rms_mm", nlohmann::json(nullptr));
  metrics["reference_points"] = calibration.value("reference_points", nlohmann::json(nullptr));
  metrics["control_points"] = calibration.value("control_points", nlohmann::json(nullptr));
  metrics["missing_points"] = calibration.value("missing_points", nlohmann::json::array()).size();
  const nlohmann::json detection = calibration.value("detection", nlohmann::json::object());
  DetectionFigures(detection.value("frames", std::int64_t{0}), detection.value("led_frames", std::int64_t{0}),
                   detection.value("false_markers", std::int64_t{0}), metrics);
  const nlohmann::json camera = report["drift"].value("rate_mm_per_m", nlohmann::json(nullptr));
  const nlohmann::json exact = report["truth"].value("drift_rate_mm_per_m", nlohmann::json(nullptr));
  metrics["drift_rate_mm_per_m"] = camera;
  metrics["drift_truth_mm_per_m"] = exact;
  metrics["drift_error_mm_per_m"] =
      camera.is_number() && exact.is_number() ? nlohmann::json(camera.get<double>() - exact.get<double>()) : nullptr;
  result["timing"]["simulated_s"] = report["timing"].value("simulated_s", nlohmann::json(nullptr));
}

}  // namespace

std::string SweepJobFile(const std::string& out_dir, const std::string& id) {
  return (std::filesystem::path(out_dir) / "jobs" / (id + ".json")).string();
}

nlohmann::json RunSweepJob(const SweepSpec& spec, const SweepJob& job, const std::string& out_dir) {
  const auto start = Clock::now();
  const sim::Scenario scenario = SweepJobScenario(spec, job);
  nlohmann::json result;
  result["id"] = job.id;
  result["index"] = job.index;
  result["replicate"] = job.replicate;
  result["seed"] = job.seed;
  result["axes"] = nlohmann::json::object();
  for (std::size_t a = 0; a < spec.axes.size(); ++a)
    result["axes"][spec.axes[a].path] = spec.axes[a].labels[job.value_index[a]];
  result["status"] = "ok";
  result["note"] = nullptr;
  result["metrics"] = nlohmann::json::object();
  if (spec.metrics == SweepMetrics::kDrift) {
    RunDriftJob(scenario, (std::filesystem::path(out_dir) / "work" / job.id).string(), result);
  } else {
    RunCalibrationJob(scenario, StaticRenderCacheFile(spec, job, out_dir), result);
  }
  result["timing"]["wall_s"] = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace navcal::tools
