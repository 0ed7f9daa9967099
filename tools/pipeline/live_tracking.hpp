#pragma once

#include <atomic>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>

#include "core/base/pose2.hpp"
#include "core/evaluation/alignment.hpp"
#include "core/evaluation/camera_track.hpp"
#include "core/evaluation/evaluation.hpp"
#include "tools/io/calibration_file.hpp"
#include "tools/pipeline/recording_evaluation.hpp"

namespace navcal::tools {

/// How the running comparison places the odometry on the floor and measures its error.
struct LiveComparisonConfig {
  core::AlignmentConfig alignment;  ///< initial-segment fit, as the report's default
  double max_gap_s = 0.25;          ///< no camera interpolation across gaps longer than this, seconds
  double path_step_m = 0.01;        ///< path length in chords of at least this, metres (as core/drift)
  double min_distance_m = 0.5;      ///< a drift rate needs at least this much path, metres
};

/// The comparison so far, for the status line and the view.
struct LiveFigures {
  bool aligned = false;                ///< floor_from_odom is known (initial segment covered)
  std::optional<double> error_m;       ///< latest |odometry on the floor - camera|, metres
  std::optional<double> rate_m_per_m;  ///< drift slope so far (sum s e / sum s^2), metres per metre
  double distance_m = 0.0;             ///< camera path length at the paired samples, metres
  double max_error_m = 0.0;            ///< metres
};

/// A cheap running camera-vs-odometry comparison, updated per sample as data arrives: odometry
/// samples are paired with the camera position interpolated at their host time (no latency
/// correction: the final report does that), the odometry frame is fitted to the floor once the
/// initial segment is covered (core::AlignOdometry), then every paired sample adds its error to
/// the drift slope through the origin. The final figures come from core::EvaluateRecording.
class LiveComparison {
 public:
  explicit LiveComparison(LiveComparisonConfig config = {});

  /// A camera fix, host seconds (increasing), floor metres.
  void AddCamera(double t_s, const Eigen::Vector2d& point_in_floor_m);
  /// An odometry pose (odometry frame) received at host time t_s.
  void AddOdometry(double t_s, const core::Pose2& odom);

  const LiveFigures& figures() const { return figures_; }
  /// Odometry positions placed on the floor with the current alignment (empty before it), metres.
  const std::vector<Eigen::Vector2d>& odometry_in_floor() const { return odometry_in_floor_; }
  /// The fitted floor_from_odom, once aligned.
  const std::optional<core::Pose2>& floor_from_odom() const { return floor_from_odom_; }

 private:
  struct Pending {
    double t_s;
    core::Pose2 odom;
  };
  void Pair();
  void TryAlign();
  void Score(double t_s, const core::Pose2& odom, const Eigen::Vector2d& camera);
  std::optional<Eigen::Vector2d> CameraAt(double t_s) const;

  LiveComparisonConfig config_;
  std::vector<double> camera_t_;
  std::vector<Eigen::Vector2d> camera_p_;
  std::vector<Pending> pending_;  // odometry not yet bracketed by camera fixes
  // Paired samples kept until the alignment is fitted.
  std::vector<double> pair_t_;
  std::vector<core::Pose2> pair_odom_;
  std::vector<Eigen::Vector2d> pair_camera_;
  std::size_t last_align_attempt_ = 0;  // pairs at the last fit attempt
  std::optional<core::Pose2> floor_from_odom_;
  std::vector<Eigen::Vector2d> odometry_in_floor_;
  std::optional<Eigen::Vector2d> chord_end_;
  double chord_s_m_ = 0.0;
  double sum_se_ = 0.0;
  double sum_ss_ = 0.0;
  LiveFigures figures_;
};

/// The pixel that `model` maps to `point_in_floor_m` (Newton iterations on the pixel -> floor
/// model from `guess_px`); nullopt when it does not converge to 0.01 px.
std::optional<Eigen::Vector2d> FloorToPixel(const core::FloorModel& model, const Eigen::Vector2d& point_in_floor_m,
                                            const Eigen::Vector2d& guess_px);

/// What the overlay shows (as in the source experiment's video).
struct LiveViewData {
  std::vector<Eigen::Vector2d> field_px;     ///< the field outline (calibrated hull), pixels
  std::vector<Eigen::Vector2d> camera_px;    ///< camera trail, pixels (blue)
  std::vector<Eigen::Vector2d> odometry_px;  ///< odometry trail, pixels (red)
  std::optional<Eigen::Vector2d> marker_px;  ///< the marker detected in this frame (green ring)
  std::vector<std::string> text;             ///< lines drawn at the top left
};

/// Draws the overlay on a BGR copy of `image`: field outline yellow (1 px), camera trail blue
/// (3 px), odometry trail red (1 px, on top), the marker as a green ring of radius 8 px, text white.
cv::Mat DrawLiveView(const cv::Mat& image, const LiveViewData& data);

/// Where `navcal track` takes its data from and what it writes.
struct LiveTrackingConfig {
  std::string camera;                 ///< camera device ("0", "/dev/video2"); empty: use `video`
  std::string video;                  ///< video file (frame times from frames.csv beside it)
  bool realtime = false;              ///< video: pace at its recorded rate, stamp with host time
  std::string telemetry_uri;          ///< serial:PATH:BAUD, udp:[HOST:]PORT or file:PATH
  std::string out_dir;                ///< DIR: report.json, report.html, DIR/recording/
  std::string calib_path;             ///< the calibration's file, for the report's `inputs`
  double duration_s = 0.0;            ///< stop after this much frame time, seconds; 0: until the end
  bool view = false;                  ///< an OpenCV window with the overlay
  std::string view_out;               ///< write the final overlay to this PNG; empty: none
  double first_line_wait_s = 10.0;    ///< realtime video + live link: wait this long for telemetry, s
  double drain_quiet_s = 1.0;         ///< after a video ends, read a live link until it is quiet this long, s
  double drain_max_s = 3.0;           ///< ...but at most this long, seconds
  core::CameraTrackConfig track;      ///< detector and tracker
  core::EvaluationConfig evaluation;  ///< the final report's (nominal odometry from the video's meta.yaml)
  LiveComparisonConfig comparison;
};

/// How a live run ended and what it measured.
struct LiveTrackingResult {
  std::string stopped_by;  ///< "end" (video or camera finished), "duration", "signal", "window"
  std::int64_t frames = 0;
  std::int64_t telemetry_lines = 0;
  double wall_s = 0.0;
  nlohmann::json report;  ///< as written to DIR/report.json
};

/// `navcal track`: frames and telemetry in, detection and pixel -> floor per frame, a running
/// comparison on the status line and in the view, the recording DIR/recording written as data
/// arrives (flushed at least once a second), and at the end the report `navcal evaluate` gives on
/// that recording (DIR/report.json, report.html, trajectories). `stop` (set by a signal handler)
/// ends the run cleanly. Throws InputError for bad input.
LiveTrackingResult RunLiveTracking(const LiveTrackingConfig& config, const CalibrationFile& calibration,
                                   const std::atomic<bool>& stop);

}  // namespace navcal::tools
