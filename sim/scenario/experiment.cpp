#include "sim/scenario/experiment.hpp"

#include <cmath>
#include <deque>
#include <memory>
#include <numbers>

#include "core/base/config_check.hpp"
#include "core/detection/marker_detector.hpp"
#include "sim/base/random.hpp"
#include "sim/camera/frame_render_queue.hpp"
#include "sim/robot/drivers.hpp"
#include "sim/robot/robot_group.hpp"

namespace navcal::sim {
namespace {

// Runs drivers one after the other; remembers when each one ended.
class SequenceDriver : public Driver {
 public:
  explicit SequenceDriver(std::vector<std::unique_ptr<Driver>> drivers) : drivers_(std::move(drivers)) {}
  DriveCommand Update(const DriverInput& input) override {
    while (current_ < drivers_.size() && drivers_[current_]->Done()) {
      ends_s_.push_back(input.time_s);
      ++current_;
    }
    if (current_ >= drivers_.size()) return {};
    return drivers_[current_]->Update(input);
  }
  bool Done() const override {
    return current_ >= drivers_.size() || (current_ + 1 == drivers_.size() && drivers_.back()->Done());
  }
  const std::vector<double>& ends_s() const { return ends_s_; }

 private:
  std::vector<std::unique_ptr<Driver>> drivers_;
  std::size_t current_ = 0;
  std::vector<double> ends_s_;
};

// The robot pose that puts the LED over a floor point, for a heading.
core::Pose2 PoseForLed(const Scenario& s, const Eigen::Vector2d& led_m, double heading_rad) {
  const double c = std::cos(heading_rad), sn = std::sin(heading_rad);
  const double ox = s.robot.body.led_offset_x_m, oy = s.robot.body.led_offset_y_m;
  return {led_m.x() - (c * ox - sn * oy), led_m.y() - (sn * ox + c * oy), heading_rad};
}

// The brightest detection of a frame (largest flux): the robot's LED when glare is rejected.
std::optional<core::Marker> Brightest(const core::DetectionResult& result) {
  std::optional<core::Marker> best;
  for (const auto& m : result.markers) {
    if (!best || m.flux > best->flux) best = m;
  }
  return best;
}

// Where the robots other than robot 0 wait during the calibration procedure: a kilometre off the
// field, far outside the camera's view. Their boxes do not project (outside the lens' valid
// field), so the camera skips them and renders exactly the frames of robot 0 alone.
core::Pose2 ParkedPose(int robot_index) { return {-1000.0 - 10.0 * robot_index, -1000.0, 0.0}; }

PointObservation Observe(const Scenario& s, SimulatedCamera& camera, core::MarkerDetector& detector,
                         const std::string& id, const Eigen::Vector2d& led_m, double heading_rad,
                         const Eigen::Vector2d& measured_m, std::int64_t& frames, double& t_s) {
  const core::Pose2 pose = PoseForLed(s, led_m, heading_rad);
  const PoseAt still = [&pose](int robot, double) { return robot == 0 ? pose : ParkedPose(robot); };
  const std::optional<cv::Point2d> led = camera.LedPixel(pose);
  std::vector<Eigen::Vector2d> centres;
  PointObservation o;
  for (int k = 0; k < s.calibration.frames; ++k) {
    const auto tick = camera.NextFrameTime();
    t_s = tick.t_s;
    const cv::Mat image = camera.Render(tick.t_s, still);
    ++frames;
    const core::DetectionResult found = detector.Detect(image);
    bool led_seen = false;
    for (const auto& m : found.markers) {
      const bool is_led = led && std::hypot(m.px - led->x, m.py - led->y) <= kLedMatchPx;
      led_seen = led_seen || is_led;
      o.false_markers += is_led ? 0 : 1;
    }
    o.frames_led += led_seen ? 1 : 0;
    if (auto m = Brightest(found)) centres.emplace_back(m->px, m->py);
  }
  o.id = id;
  o.true_in_floor_m = led_m;
  o.measured_in_floor_m = measured_m;
  o.frames_seen = static_cast<int>(centres.size());
  if (centres.empty()) return o;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& c : centres) mean += c;
  mean /= static_cast<double>(centres.size());
  double spread = 0.0;
  for (const auto& c : centres) spread += (c - mean).squaredNorm();
  o.pixel_in_image = mean;
  o.pixel_sd_px = std::sqrt(spread / static_cast<double>(centres.size()));
  return o;
}

// The pose at `t` between the samples around it (linear; the heading along the shorter arc).
core::Pose2 InterpolatePose(const std::vector<std::pair<double, core::Pose2>>& samples, double t) {
  if (t <= samples.front().first) return samples.front().second;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    if (samples[i].first >= t) {
      const auto& [t0, a] = samples[i - 1];
      const auto& [t1, b] = samples[i];
      const double w = (t - t0) / std::max(t1 - t0, 1e-12);
      return core::Pose2{a.x_m + w * (b.x_m - a.x_m), a.y_m + w * (b.y_m - a.y_m),
                         core::WrapAngle(a.theta_rad + w * core::WrapAngle(b.theta_rad - a.theta_rad))};
    }
  }
  return samples.back().second;
}

}  // namespace

CalibrationSession RunCalibrationSession(const Scenario& s, SimulatedCamera& camera) {
  const CalibrationProcedureConfig& c = core::Validated(s.calibration);
  core::MarkerDetector detector(s.detector);
  RandomStream tape(s.seed, "calibration.tape");
  RandomStream control(s.seed, "calibration.control");
  RandomStream heading(s.seed, "calibration.heading");
  CalibrationSession session;
  double t_s = 0.0;
  auto record = [&](std::vector<PointObservation>& into, const std::string& id, const Eigen::Vector2d& led_m) {
    const Eigen::Vector2d measured = led_m + 0.001 * c.tape_sigma_mm * Eigen::Vector2d(tape.Normal(), tape.Normal());
    // A person places the robot by hand: its heading is arbitrary.
    const double theta = heading.Uniform(-std::numbers::pi, std::numbers::pi);
    PointObservation o = Observe(s, camera, detector, id, led_m, theta, measured, session.frames, t_s);
    session.led_frames += o.frames_led;
    session.false_markers += o.false_markers;
    if (o.frames_seen == 0) {
      session.missing.push_back(id);
    } else {
      into.push_back(o);
    }
  };
  int index = 0;
  for (double y : c.reference_y_mm) {
    for (double x : c.reference_x_mm)
      record(session.reference, "R" + std::to_string(++index), {x / 1000.0, y / 1000.0});
  }
  auto [x_lo, x_hi] = std::minmax_element(c.reference_x_mm.begin(), c.reference_x_mm.end());
  auto [y_lo, y_hi] = std::minmax_element(c.reference_y_mm.begin(), c.reference_y_mm.end());
  const double margin = c.control_margin_mm;
  for (int k = 0; k < c.control_points; ++k) {
    const double x = control.Uniform(*x_lo + margin, *x_hi - margin),
                 y = control.Uniform(*y_lo + margin, *y_hi - margin);
    record(session.control, "C" + std::to_string(k + 1), {x / 1000.0, y / 1000.0});
  }
  session.simulated_s = t_s;
  return session;
}

namespace {

// One robot's drivers: its route by pure pursuit, then its operator drive (its own stream).
std::unique_ptr<SequenceDriver> MakeDrivers(const DriveConfig& d, std::uint64_t robot_seed) {
  std::vector<std::unique_ptr<Driver>> drivers;
  std::vector<Waypoint> route;
  for (std::size_t i = 0; i < d.route_x_mm.size(); ++i)
    route.push_back({d.route_x_mm[i] / 1000.0, d.route_y_mm[i] / 1000.0});
  if (!route.empty()) {
    PursuitConfig pursuit;
    pursuit.speed_m_s = d.route_speed_m_s;
    drivers.push_back(std::make_unique<PurePursuitDriver>(route, pursuit));
  }
  if (d.operator_distance_m > 0.0) {
    OperatorConfig op;
    op.x_min_m = d.operator_area_mm[0] / 1000.0;
    op.y_min_m = d.operator_area_mm[1] / 1000.0;
    op.x_max_m = d.operator_area_mm[2] / 1000.0;
    op.y_max_m = d.operator_area_mm[3] / 1000.0;
    op.distance_m = d.operator_distance_m;
    op.max_speed_m_s = d.operator_max_speed_m_s;
    op.min_speed_m_s = std::min(op.min_speed_m_s, op.max_speed_m_s);
    drivers.push_back(std::make_unique<OperatorDriver>(op, robot_seed));
  }
  return std::make_unique<SequenceDriver>(std::move(drivers));
}

}  // namespace

DriveSession RunDriveSession(const Scenario& s, SimulatedCamera& camera, const DriveSink& sink, int render_threads) {
  const std::vector<RobotEntry> entries = SessionRobots(s);
  const std::size_t n = entries.size();
  std::vector<GroupRobot> members;
  for (const RobotEntry& e : entries) {
    const DriveConfig& d = core::Validated(e.drive);
    members.push_back({e.robot, core::Pose2{d.start_mm[0] / 1000.0, d.start_mm[1] / 1000.0,
                                            d.start_heading_deg * std::numbers::pi / 180.0}});
  }
  RobotGroup group(members, s.seed, s.radio_link == RadioLinkMode::kShared);
  std::vector<const SequenceDriver*> plans;
  for (std::size_t k = 0; k < n; ++k) {
    auto sequence = MakeDrivers(entries[k].drive, RobotSeed(s.seed, static_cast<int>(k)));
    plans.push_back(sequence.get());
    group.robot(static_cast<int>(k)).SetDriver(std::move(sequence));
  }
  const auto all_done = [&group] {
    for (int k = 0; k < group.size(); ++k)
      if (!group.robot(k).DriverDone()) return false;
    return true;
  };

  // Poses of the last few hundred milliseconds of each robot for motion blur at sub-frame times.
  using PoseSamples = std::vector<std::pair<double, core::Pose2>>;
  std::vector<std::deque<std::pair<double, core::Pose2>>> history(n);
  for (std::size_t k = 0; k < n; ++k)
    history[k].emplace_back(group.time_s(), group.robot(static_cast<int>(k)).TruePose());

  // The frames are rendered on worker threads; the physics runs ahead of them by up to
  // `lookahead` frames, and the sink gets each frame, then the lines that arrived after it.
  FrameRenderQueue renders(camera, render_threads);
  struct Pending {
    DriveFrame frame;
    std::vector<core::ReceivedLine> lines;
  };
  std::deque<Pending> pending;
  const std::size_t lookahead = 2 * static_cast<std::size_t>(render_threads) + 2;
  const auto deliver = [&] {
    Pending p = std::move(pending.front());
    pending.pop_front();
    p.frame.image = renders.Take();
    if (sink.frame) sink.frame(p.frame);
    if (sink.lines && !p.lines.empty()) sink.lines(p.lines);
  };

  DriveSession session;
  constexpr double kMaxDriveS = 4 * 3600.0;  // a driver that never ends is a scenario bug, not a hang
  std::optional<double> done_s;
  while (group.time_s() < kMaxDriveS) {
    const auto tick = camera.NextFrameTime();
    const double t_end = tick.t_s + tick.exposure_s;
    while (group.time_s() < t_end) {
      group.Step();
      for (std::size_t k = 0; k < n; ++k) {
        auto& h = history[k];
        h.emplace_back(group.time_s(), group.robot(static_cast<int>(k)).TruePose());
        while (h.size() > 2 && h[1].first < tick.t_s - 0.05) h.pop_front();
      }
    }
    // What this exposure needs of the histories, by value: the worker reads them later. A scene
    // that draws more robots than the session drives shows robot 0 for the others.
    auto poses = std::make_shared<std::vector<PoseSamples>>();
    for (const auto& h : history) poses->emplace_back(h.begin(), h.end());
    const PoseAt pose_at = [poses](int robot, double t) {
      const std::size_t k = static_cast<std::size_t>(robot) < poses->size() ? static_cast<std::size_t>(robot) : 0;
      return InterpolatePose((*poses)[k], t);
    };
    Pending p;
    p.frame.index = session.frames++;
    p.frame.exposure_s = tick.exposure_s;
    // Microsecond stamps, as frames.csv stores them: in-process and read-back analyses agree exactly.
    p.frame.t_s = std::round((tick.t_s + 0.5 * tick.exposure_s) * 1e6) / 1e6;
    for (std::size_t k = 0; k < n; ++k) {
      const int i = static_cast<int>(k);
      RobotFrameTruth truth;
      truth.robot_id = entries[k].id;
      truth.true_pose = pose_at(i, p.frame.t_s);
      truth.led_pixel = camera.LedPixel(i, truth.true_pose);
      truth.second_led_pixel = camera.SecondLedPixel(i, truth.true_pose);
      truth.led_height_m = entries[k].robot.body.led_height_m;
      p.frame.robots.push_back(truth);
    }
    p.frame.true_pose = p.frame.robots.front().true_pose;
    p.frame.led_pixel = p.frame.robots.front().led_pixel;
    renders.Submit(p.frame.index, tick.t_s, pose_at);
    p.lines = group.TakeArrivedLines();
    pending.push_back(std::move(p));
    if (pending.size() > lookahead) deliver();
    if (!done_s && all_done()) done_s = group.time_s();
    if (done_s && group.time_s() >= *done_s + s.drive.tail_s) break;
  }
  while (!pending.empty()) deliver();
  session.simulated_s = group.time_s();
  for (std::size_t k = 0; k < n; ++k) {
    RobotSimulation& robot = group.robot(static_cast<int>(k));
    RobotDrive drive;
    drive.robot_id = entries[k].id;
    drive.route_end_s = plans[k]->ends_s().empty() ? robot.time_s() : plans[k]->ends_s().front();
    drive.path_length_m = robot.path_length_m();
    drive.truth = robot.TakeTruth();
    drive.radio = robot.radio_stats();
    session.robots.push_back(std::move(drive));
  }
  const RobotDrive& first = session.robots.front();
  session.route_end_s = first.route_end_s;
  session.path_length_m = first.path_length_m;
  session.truth = first.truth;
  session.radio = first.radio;
  return session;
}

}  // namespace navcal::sim
