#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/base/pose2.hpp"
#include "sim/camera/camera_config.hpp"
#include "sim/camera/camera_model.hpp"
#include "sim/camera/renderer.hpp"
#include "sim/camera/scene.hpp"
#include "sim/camera/sensor.hpp"

namespace navcal::sim {

/// The pose of robot `robot_index` (0..scene.robots-1) at time `t_s`: axle midpoint and heading
/// in the floor frame. Called at sub-frame times for motion blur.
using PoseAt = std::function<core::Pose2(int robot_index, double t_s)>;

/// What a camera renders once when it is built: it depends on the camera, the scene (floor,
/// lamps, window), the sensor and the seed, and on nothing that moves.
struct StaticRender {
  cv::Mat rays;       ///< CV_32FC3: ray direction (floor frame) of each pixel centre
  cv::Mat radiance;   ///< CV_32FC1: the static scene radiance in the distorted image, sharp
  cv::Mat electrons;  ///< CV_32FC1: the same after optics and exposure
  std::string renderer_name;
};

/// The per-frame work memory of a rendering: one per thread that renders.
struct RenderBuffers {
  std::vector<ElectronPatch> patches;  ///< the last frame before read-out: the static image under these
  /// Every pose the last frame asked pose_at for: the same poses give the same electrons.
  std::vector<double> last_poses;
  bool valid = false;  ///< false until a frame was made
};

/// The simulated overhead camera. The camera is fixed, so the static scene (floor, tiles, stains,
/// boundary, lamp glare, window) is rendered ONCE with OpenGL as a supersampled pinhole view with
/// a wider field of view and remapped through the lens (a table built by inverting the
/// distortion). Each frame then starts from that image and composites only what moves, in the
/// region it covers: the robots' boxes and LEDs, ray cast through a per-pixel ray table of the
/// same lens at sub-frame times (motion blur), then the optics and sensor effects.
class SimulatedCamera {
 public:
  /// Throws std::runtime_error if no GL context can be created. Prints the GL renderer once.
  SimulatedCamera(const CameraConfig& camera, const SceneConfig& scene, const SensorConfig& sensor, std::uint64_t seed);
  /// The same fixed camera in the same room as `scene_from` (its static render shared, not
  /// repeated), with a fresh sensor noise stream and frame clock seeded by `seed`: another
  /// session of the same rig.
  SimulatedCamera(const SimulatedCamera& scene_from, std::uint64_t seed);
  /// The camera `camera, scene, sensor, seed` from its static render made before (by
  /// static_render() of a camera built from the same four): no GL context, no rendering.
  /// Throws std::runtime_error if `rendered` does not fit the camera's image.
  SimulatedCamera(const CameraConfig& camera, const SceneConfig& scene, const SensorConfig& sensor, std::uint64_t seed,
                  const StaticRender& rendered);
  ~SimulatedCamera();
  SimulatedCamera(const SimulatedCamera&) = delete;
  SimulatedCamera& operator=(const SimulatedCamera&) = delete;

  /// The finished CV_8UC1 frame whose exposure starts at `t_start_s` and lasts exposure_s(). Its
  /// sensor noise is that of frame `frame_key` (the frame's index): the image depends on the camera,
  /// the key and the poses only, so frames can be rendered on several threads, each with its own
  /// `buffers`, in any order (sim/camera/frame_render_queue.hpp).
  cv::Mat Render(std::int64_t frame_key, double t_start_s, const PoseAt& pose_at, RenderBuffers& buffers) const;
  /// The same with the camera's own buffers and keys 0, 1, 2, ... in call order.
  cv::Mat Render(double t_start_s, const PoseAt& pose_at) { return Render(rendered_++, t_start_s, pose_at, buffers_); }
  /// The next delivered frame time (jitter, dropped frames skipped) and its exposure.
  FrameClock::Tick NextFrameTime() { return clock_.Next(); }
  std::int64_t dropped_frames() const { return clock_.dropped(); }
  double exposure_s() const { return sensor_config_.exposure_s; }

  /// Exact pixel of a point at `height_m` above `point_in_floor_m` (the ground truth).
  std::optional<cv::Point2d> ProjectToImage(const cv::Point2d& point_in_floor_m, double height_m) const {
    return model_.ProjectToImage(point_in_floor_m, height_m);
  }
  /// Exact pixel of the LED of robot 0 at `pose_in_floor` (use the pose at mid-exposure for truth).
  std::optional<cv::Point2d> LedPixel(const core::Pose2& pose_in_floor) const { return LedPixel(0, pose_in_floor); }
  /// Exact pixel of the (main) LED of robot `robot_index` (its own look: LED offset and height).
  std::optional<cv::Point2d> LedPixel(int robot_index, const core::Pose2& pose_in_floor) const;
  /// Exact pixel of the second LED of robot `robot_index`; nullopt without one (or outside the image).
  std::optional<cv::Point2d> SecondLedPixel(int robot_index, const core::Pose2& pose_in_floor) const;
  /// How robot `robot_index` is drawn (SceneConfig::Look).
  const RobotAppearance& Appearance(int robot_index) const;

  const CameraModel& model() const { return model_; }
  /// Tests: with false, every pixel of a robot's footprint is sampled ns times (the reference
  /// the fast path, which decides pixels well inside or clear of the box from one ray, is
  /// compared with).
  void SetFastBody(bool fast) { fast_body_ = fast; }
  /// The static scene radiance in the distorted image (before optics and sensor), CV_32FC1.
  const cv::Mat& static_radiance() const { return static_radiance_; }
  const std::string& renderer_name() const { return renderer_name_; }
  /// What the constructor rendered (shared, not copied: treat as read-only).
  StaticRender static_render() const { return {rays_, static_radiance_, static_electrons_, renderer_name_}; }

 private:
  struct RobotSamples;
  cv::Vec3d RayAt(double u, double v) const;
  double BodyMarginM(const RobotSamples& r, const RobotPlacement& mid) const;
  void BuildAppearances();
  ElectronPatch CompositeGroup(const std::vector<RobotSamples>& robots, cv::Rect compute, cv::Rect write) const;

  CameraModel model_;
  SceneConfig scene_;
  SensorConfig sensor_config_;
  Sensor sensor_;
  FrameClock clock_;
  /// appearances_[k] draws robot k < scene_.robot_looks.size(); the last one (the scalar look)
  /// every robot beyond those.
  std::vector<RobotAppearance> appearances_;
  std::string renderer_name_;
  cv::Mat rays_;               ///< CV_32FC3: ray direction (floor frame) of each pixel centre
  cv::Mat static_radiance_;    ///< CV_32FC1, sharp
  cv::Mat static_electrons_;   ///< CV_32FC1, after optics and exposure
  cv::Mat static_sigma_;       ///< CV_32FC1, the read-out noise sigma of static_electrons_
  RenderBuffers buffers_;      ///< for Render(t_start_s, pose_at)
  bool fast_body_ = true;      ///< SetFastBody
  std::int64_t rendered_ = 0;  ///< frames made by Render(t_start_s, pose_at): the next one's key
};

}  // namespace navcal::sim
