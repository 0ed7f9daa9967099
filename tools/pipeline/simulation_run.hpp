#pragma once

#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/scenario/experiment.hpp"
#include "sim/scenario/scenario.hpp"

namespace navcal::tools {

/// Drives the scenario and writes its recording to `dir` (video.mkv, frames.csv, telemetry.log,
/// meta.yaml, truth.csv). `camera` must be fresh (its frame clock starts at 0 with the robot's).
/// `on_frame`, if set, sees every frame too (on the simulation thread; the video is encoded on a
/// second thread).
sim::DriveSession SimulateRecording(const sim::Scenario& scenario, sim::SimulatedCamera& camera, const std::string& dir,
                                    const std::function<void(const sim::DriveFrame&)>& on_frame = {});

/// The seed the drive's camera uses: distinct from the calibration session's, so that their
/// sensor noise is independent.
std::uint64_t DriveCameraSeed(const sim::Scenario& scenario);

/// Everything `navcal run` does: calibration procedure, fit, drive, evaluation, report.
/// Returns report.json; writes DIR/{report.json, report.html, plots/, calib.yaml, calibration/,
/// recording/, trajectories}.
nlohmann::json RunExperiment(const sim::Scenario& scenario, const std::string& out_dir, bool progress);

}  // namespace navcal::tools
