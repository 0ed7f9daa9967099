#pragma once

#include <functional>
#include <string>

#include "core/evaluation/camera_track.hpp"
#include "sim/scenario/experiment.hpp"
#include "sim/scenario/scenario.hpp"
#include "tools/pipeline/group_evaluation.hpp"
#include "tools/report/run_report.hpp"

namespace navcal::tools {

/// What a simulated recording holds besides frames.csv, telemetry.log, meta.yaml and truth.csv.
struct SimulatedRecordingOptions {
  bool video = true;  ///< video.mkv, lossless (~150 KB a noisy 640 x 480 frame); `navcal simulate` always writes it
  /// Set: every frame is tracked with it (on the simulation thread) and its output is written to
  /// detections.csv and track_events.csv, what `navcal evaluate` needs without the video.
  core::CameraTracker* tracker = nullptr;
};

/// Drives the scenario and writes its recording to `dir` (video.mkv and/or detections.csv with
/// track_events.csv, frames.csv, telemetry.log, meta.yaml, truth.csv). `camera` must be fresh (its
/// frame clock starts at 0 with the robot's). `on_frame`, if set, sees every frame too (on the
/// simulation thread; the files are written on a second thread). Without a video `options` needs
/// a tracker (else std::logic_error).
sim::DriveSession SimulateRecording(const sim::Scenario& scenario, sim::SimulatedCamera& camera, const std::string& dir,
                                    const std::function<void(const sim::DriveFrame&)>& on_frame = {},
                                    const SimulatedRecordingOptions& options = {});

/// The seed the drive's camera uses: distinct from the calibration session's, so that their
/// sensor noise is independent.
std::uint64_t DriveCameraSeed(const sim::Scenario& scenario);

/// A simulated group's geometry: the scenario's optical centre, robots[0]'s LED height as the
/// calibration height (the calibration procedure uses that robot), every robot's LED height.
GroupGeometry SimulatedGroupGeometry(const sim::Scenario& scenario);

/// The direction from the main LED to the second LED in the robot frame of robots[0] (the
/// camera track's pair heading offset), radians; 0 for one-LED robots.
double PairHeadingOffset(const sim::Scenario& scenario);

/// The control-point figures of one fitted model: RMS distance of its mapped control pixels to
/// their measured and to their exact floor positions, mm; null when the model is not fitted or
/// there are no control points.
ControlFigures ControlPointFigures(const core::ModelFit& fit, const std::vector<sim::PointObservation>& control);

/// The publication's figures a scenario declares, on the calibration rows of the polynomial
/// orders they are for (`paper_control_rms_mm`); nothing when it declares none.
void AddPaperFigures(const sim::PaperFigures& paper, CalibrationReport& calibration);

/// Everything `navcal run` does: calibration procedure, fit, drive, evaluation, report.
/// Returns what it wrote to report.json; writes DIR/{report.json, report.html, plots/, calib.yaml, calibration/,
/// recording/, trajectories}. The recording keeps the tracker's detections always and the video
/// only with `keep_video` (`navcal run --keep-video`).
RunReport RunExperiment(const sim::Scenario& scenario, const std::string& out_dir, bool progress,
                        bool keep_video = false);

}  // namespace navcal::tools
