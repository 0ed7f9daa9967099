#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "core/telemetry/telemetry_source.hpp"
#include "sim/camera/camera.hpp"
#include "sim/robot/robot_simulation.hpp"
#include "sim/scenario/scenario.hpp"

namespace navcal::sim {

/// The marker seen at one point of the calibration procedure.
struct PointObservation {
  std::string id;                       ///< "R1".. for reference points, "C1".. for control points
  Eigen::Vector2d pixel_in_image;       ///< centroid averaged over the frames, pixels
  double pixel_sd_px = 0.0;             ///< spread of the per-frame centroids (RMS distance to the mean), pixels
  Eigen::Vector2d measured_in_floor_m;  ///< what the tape or rangefinder says (truth plus its error), metres
  Eigen::Vector2d true_in_floor_m;      ///< exact floor position of the LED, metres
  int frames_seen = 0;                  ///< frames in which the marker was detected
  int frames_led = 0;                   ///< frames with a detection within kLedMatchPx of the exact LED pixel
  int false_markers = 0;                ///< detections farther than that from the LED, summed over the frames
};

/// A detection this close to the exact LED pixel is the LED, pixels (blur and noise move the
/// centroid by tenths of a pixel; glare spots lie tens of pixels away).
inline constexpr double kLedMatchPx = 3.0;

/// What the calibration procedure recorded.
struct CalibrationSession {
  std::vector<PointObservation> reference;  ///< the grid (points never seen are left out)
  std::vector<PointObservation> control;    ///< the arbitrary validation points
  std::vector<std::string> missing;         ///< ids of points where no marker was detected
  std::int64_t frames = 0;                  ///< frames rendered
  std::int64_t led_frames = 0;              ///< frames in which the LED was detected (all points, missing ones too)
  std::int64_t false_markers = 0;           ///< detections that are not the LED, over all frames
  double simulated_s = 0.0;
};

/// Places the robot at every reference point of the grid and at the control points (drawn from
/// the stream "calibration.control"), renders `frames` frames at each, detects the marker with
/// the scenario's detector and averages its pixel. The floor coordinates get the tape error
/// (stream "calibration.tape"). With several robots, robot 0 is the calibration robot (its LED
/// height is the calibration height) and the others are parked far outside the camera's view.
CalibrationSession RunCalibrationSession(const Scenario& scenario, SimulatedCamera& camera);

/// One robot at one frame of a drive: the exact truth the camera is compared with.
struct RobotFrameTruth {
  int robot_id = 1;                             ///< its radio id
  core::Pose2 true_pose;                        ///< exact axle-midpoint pose at the frame's t_s
  std::optional<cv::Point2d> led_pixel;         ///< exact (main) LED pixel at t_s; nullopt outside the image
  std::optional<cv::Point2d> second_led_pixel;  ///< the second LED's, for a two-LED marker
  double led_height_m = 0.15;                   ///< its LEDs above the floor, metres
};

/// One frame of a drive as the simulator saw it.
struct DriveFrame {
  std::int64_t index = 0;
  double t_s = 0.0;  ///< host time of the frame: the middle of its exposure, seconds
  double exposure_s = 0.0;
  cv::Mat image;                         ///< CV_8UC1
  core::Pose2 true_pose;                 ///< exact axle-midpoint pose at t_s
  std::optional<cv::Point2d> led_pixel;  ///< exact LED pixel at t_s
  std::vector<RobotFrameTruth> robots;   ///< every robot, scenario order (robots[0]: true_pose, led_pixel above)
};

/// Where a drive's output goes: frames and telemetry lines as they happen.
struct DriveSink {
  std::function<void(const DriveFrame&)> frame;
  std::function<void(const std::vector<core::ReceivedLine>&)> lines;
};

/// What one robot of a drive leaves besides the recording.
struct RobotDrive {
  int robot_id = 1;                ///< its radio id (in every line it sent)
  std::vector<TruthSample> truth;  ///< exact state at every telemetry stamp of this robot
  double path_length_m = 0.0;      ///< true path length of its whole drive, metres
  double route_end_s = 0.0;        ///< host time at which its route ended and its operator drive began
  /// Its link's counters; with `radio_link: shared` every robot has the shared link's counters.
  RadioStats radio;
};

/// What a drive leaves besides its recording.
struct DriveSession {
  std::vector<TruthSample> truth;  ///< exact state at every telemetry stamp (robot 0)
  double simulated_s = 0.0;
  std::int64_t frames = 0;
  double route_end_s = 0.0;        ///< host time at which the route ended and the operator drive began (robot 0)
  double path_length_m = 0.0;      ///< true path length of the whole drive (robot 0)
  RadioStats radio;                ///< robot 0's link (with a shared link: the link's)
  std::vector<RobotDrive> robots;  ///< every robot, scenario order (robots[0] repeats the fields above)
};

/// Drives every robot of the scenario (SessionRobots) at once on one floor: each its route and
/// then its operator drive in one odometry run; the session ends when every robot is done, plus
/// the tail. Renders every camera frame and hands frames and received telemetry lines (every
/// robot's, one stream in arrival order) to `sink`, in order, on the calling thread. The frames
/// are rendered on `render_threads` worker threads while the physics runs ahead
/// (FrameRenderQueue); the result is the same for any number of threads.
DriveSession RunDriveSession(const Scenario& scenario, SimulatedCamera& camera, const DriveSink& sink,
                             int render_threads = 1);

}  // namespace navcal::sim
