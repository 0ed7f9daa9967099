#include "tools/pipeline/live_tracking.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/LU>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/base/atomic_file.hpp"
#include "core/base/error.hpp"
#include "core/calibration/floor_to_pixel.hpp"
#include "core/evaluation/robot_association.hpp"
#include "core/io/frame_sources.hpp"
#include "core/io/recording.hpp"
#include "core/telemetry/telemetry_log.hpp"
#include "core/telemetry/telemetry_protocol.hpp"
#include "tools/io/telemetry_sources.hpp"
#include "tools/pipeline/live_telemetry_feed.hpp"
#include "tools/pipeline/live_view.hpp"
#include "tools/pipeline/recording_evaluation.hpp"

namespace navcal::tools {

namespace {

using Clock = std::chrono::steady_clock;

void SleepS(double s) {
  if (s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(s));
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  if (!in) return {};
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// The odometry_* keys of a meta.yaml (a recording's), to carry the robot's nominal parameters
// into the new recording.
std::vector<std::pair<std::string, std::string>> OdometryKeys(const std::string& meta_text) {
  std::vector<std::pair<std::string, std::string>> keys;
  try {
    const YAML::Node meta = YAML::Load(meta_text);
    if (!meta.IsMap()) return keys;
    for (const auto& entry : meta) {
      const std::string key = entry.first.Scalar();
      if (key.rfind("odometry_", 0) == 0 && entry.second.IsScalar()) keys.emplace_back(key, entry.second.Scalar());
    }
  } catch (const YAML::Exception&) {
  }
  return keys;
}

/// Counts over the last second for the status line.
struct RateCounter {
  double window_start_s = 0.0;
  std::int64_t count = 0;
  double rate_hz = 0.0;
  void Tick(double now_s, std::int64_t n = 1) {
    count += n;
    if (window_start_s == 0.0) window_start_s = now_s;
    if (now_s - window_start_s >= 1.0) {
      rate_hz = static_cast<double>(count) / (now_s - window_start_s);
      count = 0;
      window_start_s = now_s;
    }
  }
};

std::string Mm(const std::optional<double>& m, const char* unit) {
  return m ? fmt::format("{:.1f} {}", 1000.0 * *m, unit) : std::string("-");
}

class LiveRun {
 public:
  LiveRun(const LiveTrackingConfig& config, const CalibrationFile& calibration, const std::atomic<bool>& stop)
      : config_(config),
        calibration_(calibration),
        stop_(stop),
        tracker_(calibration.model, calibration.hull_px, config.track),
        comparison_(config.comparison),
        stderr_tty_(isatty(STDERR_FILENO) != 0) {}

  LiveTrackingResult Run();

 private:
  void OpenSources();
  void HandleLines(std::vector<core::ReceivedLine>& lines);
  void HandleFrame(core::Frame& frame);
  void UpdateOverlay(const std::optional<core::TrackPoint>& point);
  LiveViewData ViewData() const;
  void UpdateLabels(double t_s);
  void Status(bool final_line);
  bool StopRequested() const { return stop_.load(); }

  const LiveTrackingConfig& config_;
  const CalibrationFile& calibration_;
  const std::atomic<bool>& stop_;
  std::unique_ptr<core::FrameSource> frames_;
  bool video_ = false;
  std::unique_ptr<TelemetryFeed> telemetry_;
  std::string meta_text_;
  std::unique_ptr<core::RecordingWriter> writer_;
  std::vector<core::ReceivedLine> early_lines_;  // before the first frame fixes the video size
  core::CameraTracker tracker_;
  core::TelemetryChecker checker_;
  core::TelemetryLog log_;
  std::optional<int> robot_id_;
  std::set<int> robot_ids_;               // every robot id whose lines arrived
  std::map<int, int> track_robot_;        // tracker id -> robot id, from the last association
  double last_association_t_s_ = -1e300;  // frame time of the last association
  LiveComparison comparison_;
  std::vector<Eigen::Vector2d> camera_px_;
  std::vector<Eigen::Vector2d> odometry_px_;
  std::optional<Eigen::Vector2d> marker_px_;
  std::vector<std::pair<Eigen::Vector2d, std::string>> labels_;
  bool marker_locked_ = false;
  cv::Mat last_image_;
  std::int64_t frames_seen_ = 0;
  std::int64_t lines_seen_ = 0;
  std::optional<double> first_frame_t_s_;
  double last_frame_t_s_ = 0.0;
  double last_flush_wall_s_ = 0.0;
  double last_status_wall_s_ = 0.0;
  RateCounter fps_;
  RateCounter line_rate_;
  bool stderr_tty_;
  bool window_open_ = false;
};

void LiveRun::OpenSources() {
  video_ = !config_.frames.video.empty();
  std::vector<TelemetryUri> uris;
  for (const std::string& text : TelemetryUris(config_)) {
    uris.push_back(ParseTelemetryUri(text));
    const bool file = uris.back().kind == TelemetryUri::Kind::kFile;
    if (video_ && !config_.realtime && !file) {
      throw core::InputError("--video with a live telemetry link (" + uris.back().text +
                             ") needs --realtime: the frames must be stamped with the host clock");
    }
  }
  frames_ = OpenFrameSource(config_.frames, "track");
  if (video_) meta_text_ = ReadText((std::filesystem::path(config_.frames.video).parent_path() / "meta.yaml").string());
  // A file is replayed on the host clock whenever the frames are (camera, --realtime).
  std::vector<std::unique_ptr<TelemetryFeed>> feeds;
  for (const TelemetryUri& uri : uris)
    feeds.push_back(OpenTelemetryFeed(uri.text, uri.kind == TelemetryUri::Kind::kFile, !video_ || config_.realtime));
  telemetry_ = MergeTelemetryFeeds(std::move(feeds));
}

void LiveRun::HandleLines(std::vector<core::ReceivedLine>& lines) {
  std::int64_t accepted = 0;  // the status line's rate is of samples: a flood of bad lines is not telemetry
  for (auto& line : lines) {
    ++lines_seen_;
    if (writer_) {
      writer_->AddTelemetry(line);
    } else {
      early_lines_.push_back(line);
    }
    if (auto sample = checker_.Accept(line)) {
      ++accepted;
      if (!robot_id_) robot_id_ = sample->sample.robot_id;
      robot_ids_.insert(sample->sample.robot_id);
      if (sample->sample.robot_id == *robot_id_) {
        const auto& s = sample->sample;
        comparison_.AddOdometry(sample->host_time_s,
                                {1e-6 * static_cast<double>(s.x_um), 1e-6 * static_cast<double>(s.y_um),
                                 1e-6 * static_cast<double>(s.theta_urad)});
      }
      log_.samples.push_back(std::move(*sample));
    }
  }
  line_rate_.Tick(SteadyClockSeconds(), accepted);
  lines.clear();
}

void LiveRun::HandleFrame(core::Frame& frame) {
  if (frame.image.channels() != 1) {
    cv::Mat grey;
    cv::cvtColor(frame.image, grey, frame.image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
    frame.image = grey;
  }
  if (frame.image.depth() != CV_8U) frame.image = core::ToGrey(frame.image);
  if (!writer_) {
    core::RecordingMeta meta;
    meta.camera = video_ ? "video " + config_.frames.video : "camera " + config_.frames.camera;
    meta.width_px = frame.image.cols;
    meta.height_px = frame.image.rows;
    if (auto* video = dynamic_cast<core::VideoFileSource*>(frames_.get())) meta.fps = video->fps();
    meta.extra = OdometryKeys(meta_text_);
    meta.extra.emplace_back("telemetry", fmt::format("{}", fmt::join(TelemetryUris(config_), " ")));
    meta.detections = true;  // the tracker's output beside the video: `evaluate --camera-source detections`
    writer_ = std::make_unique<core::RecordingWriter>(config_.out_dir + "/recording", meta);
    for (const auto& line : early_lines_) writer_->AddTelemetry(line);
    early_lines_.clear();
  }
  const std::int64_t index = writer_->AddFrame(frame.image, frame.t_s, 0.0);
  const std::optional<core::TrackPoint> point = tracker_.Process(frame);
  writer_->AddTracking(index, frame.t_s, tracker_.last());
  if (point) comparison_.AddCamera(point->t_s, point->point_in_floor_m);
  ++frames_seen_;
  last_frame_t_s_ = frame.t_s;
  fps_.Tick(SteadyClockSeconds());
  UpdateOverlay(point);
  UpdateLabels(frame.t_s);
  last_image_ = frame.image;
}

// Several robots: the tracks matched to the telemetry streams so far (every 2 s of frame time:
// each association looks at the whole run, a few milliseconds for minutes of data), so that the
// view names each marker's robot.
void LiveRun::UpdateLabels(double t_s) {
  if (robot_ids_.size() < 2) return;
  if (t_s - last_association_t_s_ >= 2.0) {
    last_association_t_s_ = t_s;
    const core::CameraTrack so_far = tracker_.Finish();  // what it has so far; tracking goes on
    const core::AssociationResult a = core::AssociateTracks(so_far.tracklets, core::SplitByRobot(log_.samples));
    track_robot_.clear();
    for (const auto& m : a.tracklets)
      if (m.robot_id) track_robot_[m.track_id] = *m.robot_id;
  }
  labels_.clear();
  for (const auto& m : tracker_.last().markers) {
    const auto robot = track_robot_.find(m.id);
    labels_.emplace_back(Eigen::Vector2d(m.led.px, m.led.py), robot != track_robot_.end()
                                                                  ? "robot " + std::to_string(robot->second)
                                                                  : "track " + std::to_string(m.id));
  }
}

void LiveRun::UpdateOverlay(const std::optional<core::TrackPoint>& point) {
  marker_locked_ = point.has_value();
  marker_px_.reset();
  if (point) {
    marker_px_ = Eigen::Vector2d(point->marker.px, point->marker.py);
    // The trail is for the eye; 100k points (an hour at 25 Hz) are plenty.
    if (camera_px_.size() < 100000) camera_px_.push_back(*marker_px_);
  }
  const auto& floor = comparison_.odometry_in_floor();
  while (odometry_px_.size() < floor.size() && odometry_px_.size() < 100000) {
    Eigen::Vector2d guess = !odometry_px_.empty() ? odometry_px_.back()
                            : !camera_px_.empty() ? camera_px_.front()
                                                  : Eigen::Vector2d(last_image_.cols / 2.0, last_image_.rows / 2.0);
    const auto px = core::FloorToPixel(calibration_.model, floor[odometry_px_.size()], guess);
    odometry_px_.push_back(px ? *px : guess);
  }
}

LiveViewData LiveRun::ViewData() const {
  LiveViewData data;
  data.field_px = calibration_.hull_px;
  data.camera_px = camera_px_;
  data.odometry_px = odometry_px_;
  data.marker_px = marker_px_;
  data.labels = labels_;
  const LiveFigures& f = comparison_.figures();
  const double t = first_frame_t_s_ ? last_frame_t_s_ - *first_frame_t_s_ : 0.0;
  data.text.push_back(
      fmt::format("t {:.1f} s  error {}  drift {}", t, Mm(f.error_m, "mm"), Mm(f.rate_m_per_m, "mm/m")));
  data.text.push_back(fmt::format("{:.1f} fps  marker {}  telemetry {:.0f} Hz  bad {}", fps_.rate_hz,
                                  marker_locked_ ? "locked" : "lost", line_rate_.rate_hz, checker_.stats().bad_lines));
  data.text.push_back("camera: blue  odometry: red" + std::string(f.aligned ? "" : " (aligning)"));
  return data;
}

void LiveRun::Status(bool final_line) {
  const double now = SteadyClockSeconds();
  const double every_s = stderr_tty_ ? 0.25 : 1.0;
  if (!final_line && now - last_status_wall_s_ < every_s) return;
  last_status_wall_s_ = now;
  const LiveFigures& f = comparison_.figures();
  const double t = first_frame_t_s_ ? last_frame_t_s_ - *first_frame_t_s_ : 0.0;
  const std::string line =
      fmt::format("track {:6.1f} s | {:4.1f} fps | marker {} | telem {:4.0f} Hz, {} bad | err {} | drift {}", t,
                  fps_.rate_hz, marker_locked_ ? "lock" : "lost", line_rate_.rate_hz, checker_.stats().bad_lines,
                  Mm(f.error_m, "mm"), Mm(f.rate_m_per_m, "mm/m"));
  if (stderr_tty_) {
    std::cerr << "\r\033[K" << line << (final_line ? "\n" : "") << std::flush;
  } else {
    std::cerr << line << "\n";
  }
}

LiveTrackingResult LiveRun::Run() {
  const double wall_start = SteadyClockSeconds();
  if (config_.view && std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr) {
    throw core::InputError("--view needs a display (DISPLAY is not set); use --view-out FILE.png");
  }
  OpenSources();
  LiveTrackingResult result;
  std::vector<core::ReceivedLine> lines;

  // A video replayed against a live link starts with the link's first valid line, as the robot
  // and the camera started together when it was recorded; a stray or garbage datagram does not
  // start it (the lines before are kept and counted all the same).
  if (video_ && config_.realtime && telemetry_->live()) {
    // Said once the link is open, so that whoever feeds it knows nothing sent from now is lost.
    std::cerr << "navcal track: waiting for telemetry on " << fmt::format("{}", fmt::join(TelemetryUris(config_), ", "))
              << std::endl;
    const double deadline = SteadyClockSeconds() + config_.first_line_wait_s;
    bool started = false;
    std::size_t checked = 0;
    while (!started && !StopRequested() && SteadyClockSeconds() < deadline) {
      telemetry_->Poll(0.0, lines);
      for (; checked < lines.size() && !started; ++checked)
        started = core::ParseTelemetryLine(lines[checked].text).sample.has_value();
      if (!started) SleepS(0.005);
    }
    if (!started && !StopRequested()) {
      std::cerr << "navcal track: no valid telemetry line after " << config_.first_line_wait_s
                << " s; starting the video anyway\n";
    }
  }

  result.stopped_by = "end";
  double host0 = 0.0, recorded0 = 0.0;
  while (true) {
    if (StopRequested()) {
      result.stopped_by = "signal";
      break;
    }
    std::optional<core::Frame> frame = frames_->Next();
    if (!frame) break;
    if (video_ && config_.realtime) {
      // Paced at the recorded rate and stamped with the host time it is due at, as a camera would.
      if (!first_frame_t_s_) {
        host0 = SteadyClockSeconds();
        recorded0 = frame->t_s;
      }
      const double due = host0 + (frame->t_s - recorded0);
      while (!StopRequested() && SteadyClockSeconds() < due) SleepS(std::min(0.02, due - SteadyClockSeconds()));
      if (StopRequested()) continue;
      frame->t_s = due;
    } else if (!video_) {
      frame->t_s = SteadyClockSeconds();  // CameraSource counts from its opening; links stamp with this clock
    }
    frame->t_s = Microseconds(frame->t_s);
    if (!first_frame_t_s_) {
      telemetry_->Start(frame->t_s, video_ && config_.realtime ? std::optional<double>(recorded0) : std::nullopt);
      first_frame_t_s_ = frame->t_s;
    }
    if (config_.duration_s > 0 && frame->t_s - *first_frame_t_s_ >= config_.duration_s) {
      result.stopped_by = "duration";
      break;
    }
    telemetry_->Poll(frame->t_s, lines);
    HandleLines(lines);
    HandleFrame(*frame);

    const double now = SteadyClockSeconds();
    if (now - last_flush_wall_s_ >= 1.0) {
      writer_->Flush();  // crash safety: at most a second is lost to a SIGKILL
      last_flush_wall_s_ = now;
    }
    if (config_.view) {
      cv::imshow("navcal track", DrawLiveView(last_image_, ViewData()));
      window_open_ = true;
      const int key = cv::waitKey(1);
      if (key == 'q' || key == 27) {
        result.stopped_by = "window";
        break;
      }
    }
    Status(false);
  }

  // What arrived up to the end: the rest of a log read at full speed, or a live link until quiet.
  if (result.stopped_by == "end") {
    if (!telemetry_->live() && video_ && !config_.realtime) {
      telemetry_->Rest(lines);
      HandleLines(lines);
    } else if (telemetry_->live() && video_) {
      const double start = SteadyClockSeconds();
      double last_line = start;
      while (!StopRequested()) {
        const double now = SteadyClockSeconds();
        if (now - last_line >= config_.drain_quiet_s || now - start >= config_.drain_max_s) break;
        telemetry_->Poll(now, lines);
        if (!lines.empty()) last_line = now;
        HandleLines(lines);
        SleepS(0.01);
      }
    }
  }
  telemetry_.reset();  // stops a reader thread
  if (window_open_) cv::destroyWindow("navcal track");
  Status(true);
  if (!writer_)
    throw core::InputError((video_ ? config_.frames.video : "camera " + config_.frames.camera) + ": no frames");
  writer_->Close();

  if (!config_.view_out.empty()) {
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", DrawLiveView(last_image_, ViewData()), png)) {
      throw std::runtime_error(config_.view_out + ": cannot encode the overlay");
    }
    core::WriteFileAtomic(config_.view_out, std::string(png.begin(), png.end()));
  }

  // The report `navcal evaluate` gives on the recording just written (same tracker, same checker,
  // same microsecond times).
  core::CameraTrack camera = tracker_.Finish();
  camera.corrupt_frames = frames_->corrupt_frames();
  log_.stats = checker_.stats();
  core::EvaluationConfig evaluation_config = config_.evaluation;
  evaluation_config.nominal_odometry = OdometryFromMeta(meta_text_);
  const std::string recording = config_.out_dir + "/recording";
  RecordingEvaluation evaluation;
  std::optional<GroupEvaluation> group;
  RunReport run_report;
  try {
    if (RobotIdCount(log_) > 1) {
      // Several robots' lines: each robot against its own stream, tracks matched by their motion.
      GroupGeometry geometry = config_.group;
      if (video_ && !geometry.camera_centre_m) geometry = GroupGeometryFromMeta(meta_text_);
      group = EvaluateGroup(camera, log_, calibration_.model, geometry, evaluation_config);
      run_report = MakeGroupReport(*group, camera);
    } else {
      evaluation = EvaluateTrackAndTelemetry(std::move(camera), std::move(log_), calibration_.model, evaluation_config);
      run_report = evaluation.report;
    }
  } catch (const core::InputError& e) {
    throw core::InputError(recording + ": " + e.what());
  }
  run_report.camera->source = "live";
  nlohmann::json report = run_report;
  report["inputs"] = {{"recording", recording},
                      {"calib", config_.calib_path},
                      {"telemetry", fmt::format("{}", fmt::join(TelemetryUris(config_), " "))}};
  if (video_) {
    report["inputs"]["video"] = config_.frames.video;
  } else {
    report["inputs"]["camera"] = config_.frames.camera;
  }
  result.frames = frames_seen_;
  result.telemetry_lines = lines_seen_;
  result.wall_s = SteadyClockSeconds() - wall_start;
  report["live"] = {{"stopped_by", result.stopped_by},
                    {"realtime", video_ ? config_.realtime : true},
                    {"frames", result.frames},
                    {"telemetry_lines", result.telemetry_lines},
                    {"wall_s", result.wall_s}};
  if (group)
    WriteGroupDir(config_.out_dir, *group, report.get<RunReport>());
  else
    WriteEvaluationDir(config_.out_dir, evaluation, report);
  result.report = std::move(report);
  return result;
}

}  // namespace

std::vector<std::string> TelemetryUris(const LiveTrackingConfig& config) {
  std::vector<std::string> uris{config.telemetry_uri};
  uris.insert(uris.end(), config.more_telemetry_uris.begin(), config.more_telemetry_uris.end());
  return uris;
}

LiveTrackingResult RunLiveTracking(const LiveTrackingConfig& config, const CalibrationFile& calibration,
                                   const std::atomic<bool>& stop) {
  LiveRun run(config, calibration, stop);
  return run.Run();
}

}  // namespace navcal::tools
