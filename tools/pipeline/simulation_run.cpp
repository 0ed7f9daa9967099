#include "tools/pipeline/simulation_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <unistd.h>

#include "core/base/atomic_file.hpp"
#include "core/io/recording.hpp"
#include "sim/base/random.hpp"
#include "sim/camera/frame_render_queue.hpp"
#include "tools/io/calibration_file.hpp"
#include "tools/pipeline/group_evaluation.hpp"
#include "tools/pipeline/recording_evaluation.hpp"
#include "tools/report/calibration_report.hpp"

namespace navcal::tools {
namespace {

using Clock = std::chrono::steady_clock;

double RmsMm(const std::vector<Eigen::Vector2d>& errors_m) {
  double sum = 0.0;
  for (const auto& e : errors_m) sum += e.squaredNorm();
  return errors_m.empty() ? NAN : 1000.0 * std::sqrt(sum / static_cast<double>(errors_m.size()));
}

// An orders row of the calibration report plus the control-point figures of that model.
ModelFitReport RowWithControl(const core::ModelFit& fit, const std::vector<sim::PointObservation>& control) {
  ModelFitReport row = MakeModelFitReport(fit);
  row.control = ControlPointFigures(fit, control);
  if (!row.note && (!fit.supported || control.empty())) row.note = control.empty() ? "no control points" : "not fitted";
  return row;
}

std::string PointsCsv(const std::vector<sim::PointObservation>& points, const core::ModelFit& chosen,
                      const std::vector<bool>* outlier) {
  std::ostringstream out;
  out.precision(10);
  out << "id,px,py,x_mm,y_mm,x_true_mm,y_true_mm,pixel_sd_px,frames,"
      << (outlier ? "residual_x_mm,residual_y_mm,outlier" : "error_x_mm,error_y_mm") << "\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const Eigen::Vector2d e =
        1000.0 *
        (outlier ? chosen.residuals_m[i] : Eigen::Vector2d(chosen.model.Map(p.pixel_in_image) - p.true_in_floor_m));
    out << p.id << "," << p.pixel_in_image.x() << "," << p.pixel_in_image.y() << "," << 1000 * p.measured_in_floor_m.x()
        << "," << 1000 * p.measured_in_floor_m.y() << "," << 1000 * p.true_in_floor_m.x() << ","
        << 1000 * p.true_in_floor_m.y() << "," << p.pixel_sd_px << "," << p.frames_seen << "," << e.x() << "," << e.y();
    if (outlier) out << "," << ((*outlier)[i] ? 1 : 0);
    out << "\n";
  }
  return out.str();
}

// The exact offset the evaluation should find: t_reference = t_estimate + offset, where the
// camera stamps frames at their true mid-exposure time and the estimate's times come from the
// fitted robot clock. Mean over the truth samples of true time minus fitted time.
std::optional<double> TrueTimeOffset(const core::EvaluationResult& result, const std::vector<sim::TruthSample>& truth) {
  if (!result.sync.clock || truth.empty()) return std::nullopt;
  double sum = 0.0;
  for (const auto& t : truth)
    sum += t.host_time_s - result.sync.clock->HostTime(1e-6 * static_cast<double>(t.robot_time_us));
  return Finite(sum / static_cast<double>(truth.size()));
}

// The RMS distance between the camera-measured LED position and the true one, over the frames in
// which the camera saw the robot, mm (truth.camera_rms_mm): the camera's own error while driving.
std::optional<double> CameraRmsMm(const std::vector<core::TrackPoint>& points,
                                  const std::map<std::int64_t, Eigen::Vector2d>& true_led_m) {
  std::vector<Eigen::Vector2d> errors;
  for (const auto& p : points)
    if (const auto it = true_led_m.find(p.frame); it != true_led_m.end())
      errors.push_back(p.point_in_floor_m - it->second);
  if (errors.empty()) return std::nullopt;
  return Finite(RmsMm(errors));
}

// The exact figures of one robot's drive, by the same definitions as the measured ones.
TruthReport ExactFigures(const std::vector<sim::TruthSample>& truth, const core::EvaluationConfig& config) {
  TruthReport figures;
  // The exact figures by the same definition as the measured ones (core's drift evaluation, the
  // same configuration), of the odometry placed by the evaluation's alignment against the exact poses.
  if (const auto exact = sim::ExactDrift(truth, config.drift, config.alignment)) {
    const DriftReport drift = MakeDriftReport(*exact, 0.0);
    figures.drift_rate_mm_per_m = drift.rate_mm_per_m;
    figures.max_error_mm = drift.max_error_mm;
    figures.final_error_mm = drift.final_error_mm;
    figures.heading_rate_deg_per_m = drift.heading_rate_deg_per_m;
  }
  core::AlignmentConfig known_start = config.alignment;
  known_start.method = core::AlignmentMethod::kKnownStart;
  if (const auto exact = sim::ExactDrift(truth, config.drift, known_start))
    figures.drift_rate_known_start_mm_per_m = MakeDriftReport(*exact, 0.0).rate_mm_per_m;
  return figures;
}

class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO)) {}
  void Say(const std::string& what) const {
    if (enabled_) std::cerr << "\r\033[K" << what << std::flush;
  }
  ~Progress() {
    if (enabled_) std::cerr << "\r\033[K";
  }

 private:
  bool enabled_;
};

}  // namespace

void AddPaperFigures(const sim::PaperFigures& paper, CalibrationReport& calibration) {
  for (auto& row : calibration.orders)
    if (row.order && *row.order >= 1 && static_cast<std::size_t>(*row.order) <= paper.control_rms_mm.size())
      row.paper_control_rms_mm = paper.control_rms_mm[static_cast<std::size_t>(*row.order) - 1];
}

ControlFigures ControlPointFigures(const core::ModelFit& fit, const std::vector<sim::PointObservation>& control) {
  ControlFigures figures;
  if (!fit.supported || control.empty()) return figures;
  std::vector<Eigen::Vector2d> measured, truth;
  for (const auto& c : control) {
    const Eigen::Vector2d mapped = fit.model.Map(c.pixel_in_image);
    measured.push_back(mapped - c.measured_in_floor_m);
    truth.push_back(mapped - c.true_in_floor_m);
  }
  figures.control_rms_mm = Finite(RmsMm(measured));
  figures.control_rms_truth_mm = Finite(RmsMm(truth));
  return figures;
}

double PairHeadingOffset(const sim::Scenario& s) {
  const sim::BodyConfig body = sim::SessionRobots(s).front().robot.body;
  if (body.second_led_offset_m.size() != 2) return 0.0;
  return std::atan2(body.second_led_offset_m[1] - body.led_offset_y_m,
                    body.second_led_offset_m[0] - body.led_offset_x_m);
}

GroupGeometry SimulatedGroupGeometry(const sim::Scenario& s) {
  GroupGeometry g;
  // The optical centre as the scenario places it: what a lab measures with a plumb line and a tape
  // (docs/evaluation.md, "LED height": 10 mm of error there moves a robot 50 mm off the calibration
  // height by about 0.2 mm).
  g.camera_centre_m = Eigen::Vector3d(s.camera.x_mm, s.camera.y_mm, s.camera.height_mm) / 1000.0;
  const std::vector<sim::RobotEntry> robots = sim::SessionRobots(s);
  g.calibration_height_m = robots.front().robot.body.led_height_m;
  for (const auto& r : robots) g.led_height_m[r.id] = r.robot.body.led_height_m;
  return g;
}

std::uint64_t DriveCameraSeed(const sim::Scenario& scenario) { return scenario.seed ^ sim::StableHash("drive.camera"); }

// The recording writer on its own thread, so that encoding and disk writes run beside the
// rendering. A bounded queue keeps memory constant.
class AsyncRecordingWriter {
 public:
  AsyncRecordingWriter(const std::string& dir, const core::RecordingMeta& meta)
      : writer_(dir, meta), thread_([this] { Work(); }) {}
  ~AsyncRecordingWriter() {
    try {
      Close();
    } catch (const std::exception&) {
      // Close() already reported through the normal path when it was called explicitly.
    }
  }
  /// A frame (with the tracker's output for it, when the recording keeps detections) and the
  /// telemetry lines that arrived before it.
  void Push(sim::DriveFrame frame, std::optional<core::TrackingResult> tracked, std::vector<core::ReceivedLine> lines) {
    Enqueue({std::move(frame), true, std::move(tracked), std::move(lines)});
  }
  /// Lines that arrived after the last frame.
  void PushLines(std::vector<core::ReceivedLine> lines) { Enqueue({{}, false, std::nullopt, std::move(lines)}); }
  void Close() {
    {
      std::lock_guard lock(mutex_);
      if (closed_) return;
      closed_ = true;
    }
    ready_.notify_one();
    thread_.join();
    writer_.Close();
    if (failed_) throw std::runtime_error("recording: " + error_);
  }

 private:
  static constexpr std::size_t kCapacity = 16;
  struct Item {
    sim::DriveFrame frame;
    bool has_frame = false;
    std::optional<core::TrackingResult> tracked;
    std::vector<core::ReceivedLine> lines;
  };
  void Enqueue(Item item) {
    std::unique_lock lock(mutex_);
    space_.wait(lock, [this] { return queue_.size() < kCapacity || failed_; });
    if (failed_) throw std::runtime_error("recording: " + error_);
    queue_.push_back(std::move(item));
    ready_.notify_one();
  }
  void Work() {
    while (true) {
      Item item;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [this] { return !queue_.empty() || closed_; });
        if (queue_.empty()) return;
        item = std::move(queue_.front());
        queue_.pop_front();
      }
      space_.notify_one();
      try {
        Write(item);
      } catch (const std::exception& e) {
        std::lock_guard lock(mutex_);
        failed_ = true;
        error_ = e.what();
        space_.notify_all();
        return;
      }
    }
  }
  void Write(const Item& item) {
    const sim::DriveFrame& f = item.frame;
    if (item.has_frame) {
      const std::int64_t index = writer_.AddFrame(f.image, f.t_s, f.exposure_s);  // no image without a video
      if (item.tracked) writer_.AddTracking(index, f.t_s, *item.tracked);
      core::TruthRow row;
      row.frame = index;
      row.t_s = f.t_s;
      row.x_mm = 1000.0 * f.true_pose.x_m;
      row.y_mm = 1000.0 * f.true_pose.y_m;
      row.theta_rad = f.true_pose.theta_rad;
      if (f.led_pixel) {
        row.led_px = f.led_pixel->x;
        row.led_py = f.led_pixel->y;
      }
      writer_.AddTruth(row);
    }
    for (const auto& line : item.lines) writer_.AddTelemetry(line);
  }

  core::RecordingWriter writer_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::deque<Item> queue_;
  bool closed_ = false;
  bool failed_ = false;
  std::string error_;
  std::thread thread_;
};

sim::DriveSession SimulateRecording(const sim::Scenario& s, sim::SimulatedCamera& camera, const std::string& dir,
                                    const std::function<void(const sim::DriveFrame&)>& on_frame,
                                    const SimulatedRecordingOptions& options) {
  if (!options.video && options.tracker == nullptr)
    throw std::logic_error("SimulateRecording: a recording without its video needs a tracker for its detections");
  core::RecordingMeta meta;
  meta.camera = fmt::format("simulated {}x{}", s.camera.width_px, s.camera.height_px);
  meta.scenario = s.name;
  meta.width_px = s.camera.width_px;
  meta.height_px = s.camera.height_px;
  meta.fps = s.sensor.fps;
  meta.simulated = true;
  meta.video = options.video;
  meta.detections = options.tracker != nullptr;
  // Lossless either way; FFVHUFF encodes ~10x faster than FFV1, which alone held a simulated run
  // to ~8x real time (the files are ~20% larger).
  meta.video_codec = core::VideoCodec::kFfvhuff;
  const auto& w = s.robot.wheels;
  meta.extra = {{"seed", std::to_string(s.seed)},
                {"odometry_left_radius_m", fmt::format("{}", w.radius_m)},
                {"odometry_right_radius_m", fmt::format("{}", w.radius_m)},
                {"odometry_track_m", fmt::format("{}", w.track_m)},
                {"odometry_counts_per_rev", std::to_string(s.robot.encoder.counts_per_rev)}};
  if (const double offset = PairHeadingOffset(s); offset != 0.0)
    meta.extra.emplace_back("pair_heading_offset_rad", fmt::format("{}", offset));
  if (sim::SessionRobots(s).size() > 1) {
    // What `evaluate --recording` needs to tell the robots apart and put their LEDs at their heights.
    const GroupGeometry g = SimulatedGroupGeometry(s);
    meta.extra.emplace_back("camera_centre_mm",
                            fmt::format("{},{},{}", 1000 * g.camera_centre_m->x(), 1000 * g.camera_centre_m->y(),
                                        1000 * g.camera_centre_m->z()));
    meta.extra.emplace_back("calibration_led_height_m", fmt::format("{}", g.calibration_height_m));
    for (const auto& [id, h] : g.led_height_m)
      meta.extra.emplace_back("led_height_m_" + std::to_string(id), fmt::format("{}", h));
  }
  AsyncRecordingWriter writer(dir, meta);
  // Lines are handed over with the frame after which they arrived, so the log keeps its order.
  std::vector<core::ReceivedLine> pending;
  sim::DriveSink sink;
  sink.lines = [&pending](const std::vector<core::ReceivedLine>& lines) {
    pending.insert(pending.end(), lines.begin(), lines.end());
  };
  sink.frame = [&](const sim::DriveFrame& f) {
    if (on_frame) on_frame(f);
    std::optional<core::TrackingResult> tracked;
    if (options.tracker != nullptr) {
      options.tracker->Process(core::Frame{f.image, f.t_s, f.index});
      tracked = options.tracker->last();
    }
    sim::DriveFrame recorded = f;
    if (!options.video) recorded.image = cv::Mat();  // only its time, truth and detections are written
    writer.Push(std::move(recorded), std::move(tracked), std::move(pending));
    pending.clear();
  };
  sim::DriveSession session = sim::RunDriveSession(s, camera, sink, sim::FrameRenderQueue::DefaultThreads());
  if (!pending.empty()) writer.PushLines(std::move(pending));
  writer.Close();
  return session;
}

RunReport RunExperiment(const sim::Scenario& s, const std::string& out, bool progress_enabled, bool keep_video) {
  const auto wall_start = Clock::now();
  const Progress progress(progress_enabled);
  std::filesystem::create_directories(out);

  // 1-2. The calibration procedure at the reference grid and the control points.
  progress.Say("calibration: placing the robot at the reference and control points");
  sim::SimulatedCamera calibration_camera(s.camera, s.scene, s.sensor, s.seed);
  const sim::CalibrationSession session = sim::RunCalibrationSession(s, calibration_camera);
  std::vector<core::ReferencePoint> reference;
  for (const auto& p : session.reference) reference.push_back({p.id, p.pixel_in_image, p.measured_in_floor_m});

  // 3. Every order, the radial model and navcal's choice, with the control-point figures.
  core::FloorCalibrationConfig calibration_config;
  calibration_config.model = core::ParseFloorModelChoice(s.calibration.model);
  calibration_config.order = s.calibration.order;
  const core::FloorCalibrationResult fit = core::CalibrateFloor(reference, calibration_config);
  WriteCalibrationFile(out + "/calib.yaml",
                       MakeCalibrationFile(fit, "simulated calibration procedure",
                                           Eigen::Vector2i(s.camera.width_px, s.camera.height_px)));
  core::WriteFileAtomic(out + "/calibration/reference_points.csv",
                        PointsCsv(session.reference, fit.chosen, &fit.outlier));
  core::WriteFileAtomic(out + "/calibration/control_points.csv", PointsCsv(session.control, fit.chosen, nullptr));
  CalibrationReport calibration = MakeCalibrationReport(fit, reference);
  calibration.orders.clear();
  for (const auto& f : fit.orders) calibration.orders.push_back(RowWithControl(f, session.control));
  AddPaperFigures(s.paper, calibration);
  if (fit.radial) calibration.radial = RowWithControl(*fit.radial, session.control);
  calibration.chosen = RowWithControl(fit.chosen, session.control);
  calibration.procedure = CalibrationProcedureReport{session.reference.size(),
                                                     session.control.size(),
                                                     session.missing,
                                                     {session.frames, session.led_frames, session.false_markers}};

  // 4. The drives, recorded as a real capture would be.
  progress.Say("drive: route and operator drive");
  // The camera track is measured as the frames are made, with the calibration as written: the
  // same code and the same pixels as `navcal evaluate` on the recording's video (--keep-video),
  // and the very markers its detections.csv keeps, which `navcal evaluate` maps again.
  const CalibrationFile calib = ReadCalibrationFile(out + "/calib.yaml");
  core::CameraTrackConfig track;
  track.detector = s.detector;
  track.tracker = s.tracker;
  track.pair_heading_offset_rad = PairHeadingOffset(s);
  const GroupGeometry geometry = SimulatedGroupGeometry(s);
  core::CameraTracker tracker(calib.model, calib.hull_px, track);
  // The same camera in the same room (one static render), with its own sensor noise.
  sim::SimulatedCamera drive_camera(calibration_camera, DriveCameraSeed(s));
  const std::string recording = out + "/recording";
  const std::vector<sim::RobotEntry> robots = sim::SessionRobots(s);
  // Robot id -> frame -> the exact floor position of its (main) LED.
  std::map<int, std::map<std::int64_t, Eigen::Vector2d>> true_led_m;
  const auto on_frame = [&](const sim::DriveFrame& f) {
    for (std::size_t k = 0; k < f.robots.size() && k < robots.size(); ++k) {
      const sim::BodyConfig& body = robots[k].robot.body;
      const core::Pose2 led = f.robots[k].true_pose * core::Pose2{body.led_offset_x_m, body.led_offset_y_m, 0.0};
      true_led_m[f.robots[k].robot_id][f.index] = Eigen::Vector2d(led.x_m, led.y_m);
    }
  };
  const sim::DriveSession drive = SimulateRecording(s, drive_camera, recording, on_frame, {keep_video, &tracker});

  // 5. The same analysis `navcal evaluate` does; telemetry and odometry parameters as written.
  progress.Say("evaluation");
  const core::RecordingReader written(recording);
  core::EvaluationConfig evaluation_config;
  evaluation_config.nominal_odometry = OdometryFromMeta(written.meta_text());
  const core::CameraTrack camera = tracker.Finish();

  RunReport report;
  std::optional<RecordingEvaluation> single;
  std::optional<GroupEvaluation> group;
  if (robots.size() > 1) {
    group = EvaluateGroup(camera, written.ReadTelemetry(), calib.model, geometry, evaluation_config);
    report = MakeGroupReport(*group, camera);
  } else {
    single = EvaluateTrackAndTelemetry(camera, written.ReadTelemetry(), calib.model, evaluation_config);
    report = single->report;
  }
  report.camera->source = "live";
  report.scenario_name = s.name;
  report.seed = s.seed;
  report.calibration = calibration;
  report.field = FieldReport{s.scene.field_length_mm, s.scene.field_width_mm};
  // Each robot's exact figures; the top level holds those of the robot whose keys it has.
  for (RobotReport& row : *report.robots) {
    const auto drive_of = std::find_if(drive.robots.begin(), drive.robots.end(),
                                       [&](const sim::RobotDrive& d) { return d.robot_id == row.robot_id; });
    if (drive_of == drive.robots.end()) continue;
    const TruthReport exact = ExactFigures(drive_of->truth, evaluation_config);
    RobotTruthReport truth;
    truth.drift_rate_mm_per_m = exact.drift_rate_mm_per_m;
    truth.max_error_mm = exact.max_error_mm;
    truth.heading_rate_deg_per_m = exact.heading_rate_deg_per_m;
    truth.distance_m = drive_of->path_length_m;
    const std::size_t k = static_cast<std::size_t>(drive_of - drive.robots.begin());
    truth.led_height_mm = 1000.0 * robots[k].robot.body.led_height_m;
    const core::CameraTrack* seen = nullptr;
    if (single) seen = &single->camera;
    if (group)
      for (const auto& r : group->robots)
        if (r.robot_id == row.robot_id && r.evaluation) seen = &r.evaluation->camera;
    if (seen) truth.camera_rms_mm = CameraRmsMm(seen->points, true_led_m[row.robot_id]);
    row.truth = truth;
  }
  const sim::RobotDrive& first = drive.robots.front();
  TruthReport truth = ExactFigures(first.truth, evaluation_config);
  for (const RobotReport& row : *report.robots)
    if (row.robot_id == report.robots->front().robot_id && row.truth) truth.camera_rms_mm = row.truth->camera_rms_mm;
  truth.distance_m = first.path_length_m;
  const core::EvaluationResult& top = single ? single->result : group->robots.front().evaluation->result;
  truth.time_offset_s = TrueTimeOffset(top, first.truth);
  truth.route_end_s = first.route_end_s;
  report.truth = truth;
  report.radio = RadioReport{drive.radio.sent, drive.radio.lost, drive.radio.overflowed, drive.radio.corrupted,
                             drive.radio.delivered};
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  report.timing = TimingReport{session.simulated_s + drive.simulated_s, wall_s, session.frames + drive.frames};
  if (group)
    WriteGroupDir(out, *group, report);
  else
    WriteEvaluationDir(out, *single, report);
  return report;
}

}  // namespace navcal::tools
