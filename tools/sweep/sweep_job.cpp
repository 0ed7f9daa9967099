#include "tools/sweep/sweep_job.hpp"

#include <chrono>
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
#include "tools/report/run_report.hpp"

namespace navcal::tools {
namespace {

using Clock = std::chrono::steady_clock;

// The chosen model's figures, as the calibration report has them.
void ChosenFigures(const ModelFitReport& chosen, SweepJobMetrics& metrics) {
  metrics.chosen_model = chosen.model;
  metrics.chosen_order = chosen.order;
  metrics.loo_rms_mm = chosen.loo_rms_mm;
  metrics.fit_rms_mm = chosen.fit_rms_mm;
  if (chosen.control) {
    metrics.control_rms_truth_mm = chosen.control->control_rms_truth_mm;
    metrics.control_rms_mm = chosen.control->control_rms_mm;
  }
}

void ProcedureFigures(const CalibrationProcedureReport& p, SweepJobMetrics& metrics) {
  metrics.reference_points = p.reference_points;
  metrics.control_points = p.control_points;
  metrics.missing_points = p.missing_points.size();
  metrics.frames = p.detection.frames;
  if (p.detection.frames > 0)
    metrics.detection_rate = static_cast<double>(p.detection.led_frames) / static_cast<double>(p.detection.frames);
  metrics.false_markers = p.detection.false_markers;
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
void RunCalibrationJob(const sim::Scenario& s, const std::optional<std::string>& cache_file, SweepJobResult& result) {
  const std::unique_ptr<sim::SimulatedCamera> camera = CalibrationCamera(s, cache_file);
  const sim::CalibrationSession session = sim::RunCalibrationSession(s, *camera);
  ProcedureFigures({session.reference.size(),
                    session.control.size(),
                    session.missing,
                    {session.frames, session.led_frames, session.false_markers}},
                   result.metrics);
  result.timing.simulated_s = session.simulated_s;
  std::vector<core::ReferencePoint> reference;
  for (const auto& p : session.reference) reference.push_back({p.id, p.pixel_in_image, p.measured_in_floor_m});
  core::FloorCalibrationConfig config;
  config.model = core::ParseFloorModelChoice(s.calibration.model);
  config.order = s.calibration.order;
  try {
    const core::FloorCalibrationResult fit = core::CalibrateFloor(reference, config);
    ModelFitReport chosen = MakeModelFitReport(fit.chosen);
    chosen.control = ControlPointFigures(fit.chosen, session.control);
    ChosenFigures(chosen, result.metrics);
  } catch (const core::InputError& e) {
    result.status = "failed";
    result.note = std::string("calibration: ") + e.what();
  }
}

// The whole experiment through RunExperiment; its report gives every figure.
void RunDriftJob(const sim::Scenario& s, const std::string& work, SweepJobResult& result) {
  RunReport report;
  try {
    report = RunExperiment(s, work, false);
  } catch (const core::InputError& e) {
    std::filesystem::remove_all(work);
    result.status = "failed";
    result.note = e.what();
    return;
  }
  std::filesystem::remove_all(work);
  SweepJobMetrics& metrics = result.metrics;
  // RunExperiment fills calibration (with its procedure), truth and timing.
  ChosenFigures(report.calibration->chosen, metrics);
  ProcedureFigures(*report.calibration->procedure, metrics);
  const auto error = [](const std::optional<double>& camera, const std::optional<double>& exact) {
    return camera && exact ? std::optional<double>(*camera - *exact) : std::nullopt;
  };
  metrics.drift_rate_mm_per_m = report.evaluation.drift.rate_mm_per_m;
  metrics.drift_truth_mm_per_m = report.truth->drift_rate_mm_per_m;
  metrics.drift_error_mm_per_m = error(metrics.drift_rate_mm_per_m, metrics.drift_truth_mm_per_m);
  if (s.robots.size() > 1 && report.robots) {
    for (const RobotReport& r : *report.robots) {
      const std::optional<double> exact = r.truth ? r.truth->drift_rate_mm_per_m : std::nullopt;
      metrics.robots.push_back({r.robot_id, r.drift.rate_mm_per_m, exact, error(r.drift.rate_mm_per_m, exact)});
    }
  }
  result.timing.simulated_s = report.timing->simulated_s;
}

}  // namespace

std::string SweepJobFile(const std::string& out_dir, const std::string& id) {
  return (std::filesystem::path(out_dir) / "jobs" / (id + ".json")).string();
}

SweepJobResult RunSweepJob(const SweepSpec& spec, const SweepJob& job, const std::string& out_dir) {
  const auto start = Clock::now();
  const sim::Scenario scenario = SweepJobScenario(spec, job);
  SweepJobResult result;
  result.id = job.id;
  result.index = job.index;
  result.replicate = job.replicate;
  result.seed = job.seed;
  for (std::size_t a = 0; a < spec.axes.size(); ++a)
    result.axes[spec.axes[a].path] = spec.axes[a].labels[job.value_index[a]];
  if (spec.metrics == SweepMetrics::kDrift) {
    RunDriftJob(scenario, (std::filesystem::path(out_dir) / "work" / job.id).string(), result);
  } else {
    RunCalibrationJob(scenario, StaticRenderCacheFile(spec, job, out_dir), result);
  }
  result.timing.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace navcal::tools
