#include "sim/robot/robot_simulation.hpp"

#include <algorithm>
#include <cmath>

#include "core/base/config_check.hpp"
#include "core/evaluation/alignment.hpp"

namespace navcal::sim {

RobotSimulation::RobotSimulation(const RobotConfig& config, std::uint64_t master_seed, core::Pose2 start_in_floor)
    : RobotSimulation(config, master_seed, start_in_floor, nullptr, nullptr) {}

RobotSimulation::RobotSimulation(const RobotConfig& config, std::uint64_t master_seed, core::Pose2 start_in_floor,
                                 PhysicsSpace& space, RadioLink* shared_radio)
    : RobotSimulation(config, master_seed, start_in_floor, &space, shared_radio) {}

RobotSimulation::RobotSimulation(const RobotConfig& config, std::uint64_t master_seed, core::Pose2 start_in_floor,
                                 PhysicsSpace* space, RadioLink* shared_radio)
    : config_(core::Validated(config)),
      world_(space ? std::make_unique<World>(*space, config, master_seed, start_in_floor)
                   : std::make_unique<World>(config, master_seed, start_in_floor)),
      motor_(config.motor),
      encoder_(config.encoder),
      imu_(config.imu, master_seed),
      firmware_(config),
      radio_(config.radio, master_seed),
      link_(shared_radio ? shared_radio : &radio_),
      clock_(config.clock),
      floor_from_odom_(start_in_floor),
      last_pose_(start_in_floor) {
  // The firmware's timers start at the first tick after the robot clock's reading at host time 0.
  const double robot_now = clock_.RobotTime(0.0);
  next_control_robot_s_ = robot_now;
  next_imu_robot_s_ = robot_now;
  next_telemetry_robot_s_ = robot_now;
  imu_last_heading_rad_ = world_->heading_rad();
  const auto counts = Counts();
  firmware_.UpdateOdometry(counts[0], counts[1]);
}

RobotSimulation::~RobotSimulation() = default;

void RobotSimulation::SetDriver(std::unique_ptr<Driver> driver) { driver_ = std::move(driver); }

std::array<std::int64_t, 2> RobotSimulation::Counts() const {
  return {encoder_.Counts(world_->wheel(0).angle_rad), encoder_.Counts(world_->wheel(1).angle_rad)};
}

void RobotSimulation::Step() {
  BeginStep();
  world_->space().Step(config_.step_s);
  EndStep();
}

void RobotSimulation::BeginStep() {
  std::array<double, 2> torque{};
  for (int i = 0; i < 2; ++i) torque[i] = motor_.WheelTorque(volts_[i], world_->wheel(i).rate_rad_s);
  world_->ApplyDriveTrain(torque);
}

void RobotSimulation::EndStep() {
  world_->FinishStep();
  ++step_count_;
  time_s_ = static_cast<double>(step_count_) * config_.step_s;  // no accumulated rounding
  const core::Pose2 pose = world_->AxlePose();
  const double dx = pose.x_m - last_pose_.x_m, dy = pose.y_m - last_pose_.y_m;
  path_length_m_ += std::sqrt(dx * dx + dy * dy);
  last_pose_ = pose;

  const double robot_now = clock_.RobotTime(time_s_);
  if (robot_now >= next_imu_robot_s_) {
    SampleImu();
    next_imu_robot_s_ += 1.0 / config_.imu.rate_hz;
  }
  if (robot_now >= next_control_robot_s_) {
    RunControl();
    next_control_robot_s_ += 1.0 / config_.pid.rate_hz;
  }
  if (robot_now >= next_telemetry_robot_s_) {
    EmitTelemetry();
    next_telemetry_robot_s_ += 1.0 / config_.telemetry.rate_hz;
  }
}

void RobotSimulation::Run(double duration_s, bool until_done) {
  const auto steps = static_cast<std::int64_t>(std::llround(duration_s / config_.step_s));
  for (std::int64_t i = 0; i < steps; ++i) {
    if (until_done && DriverDone()) return;
    Step();
  }
}

// The IMU integrates over its sample period, like a sensor with its low-pass filter: the rate is
// the heading change over the period, the acceleration the velocity change, turned into the
// robot frame.
void RobotSimulation::SampleImu() {
  const double dt = time_s_ - imu_last_time_s_;
  const double heading = world_->heading_rad();
  const std::array<double, 3> velocity = world_->AxleVelocity();
  double rate = 0.0, ax = 0.0, ay = 0.0;
  if (dt > 0.0) {
    rate = (heading - imu_last_heading_rad_) / dt;
    const double afx = (velocity[0] - imu_last_velocity_[0]) / dt, afy = (velocity[1] - imu_last_velocity_[1]) / dt;
    const double c = std::cos(heading), s = std::sin(heading);
    ax = c * afx + s * afy;
    ay = -s * afx + c * afy;
  }
  imu_last_time_s_ = time_s_;
  imu_last_heading_rad_ = heading;
  imu_last_velocity_ = velocity;
  firmware_.OnImu(imu_.Sample(rate, ax, ay));
}

void RobotSimulation::RunControl() {
  if (driver_) {
    DriverInput input;
    input.time_s = time_s_;
    input.true_pose = world_->AxlePose();
    input.odometry_pose = firmware_.odometry();
    input.odometry_pose.theta_rad = core::WrapAngle(input.odometry_pose.theta_rad);
    const DriveCommand cmd = driver_->Update(input);
    if (cmd.place_at) PlaceAt(*cmd.place_at);
    firmware_.SetCommand(cmd.v_m_s, cmd.omega_rad_s);
  } else {
    firmware_.SetCommand(0.0, 0.0);
  }
  const auto counts = Counts();
  volts_ = firmware_.ControlStep(counts[0], counts[1]);
}

void RobotSimulation::EmitTelemetry() {
  const auto counts = Counts();
  const double robot_now = clock_.RobotTime(time_s_);
  const core::TelemetrySample sample = firmware_.MakeTelemetry(robot_now, counts[0], counts[1]);
  link_->Send(core::FormatTelemetryLine(sample), time_s_);
  TruthSample t;
  t.seq = sample.seq;
  t.host_time_s = time_s_;
  t.robot_time_us = sample.robot_time_us;
  t.true_pose = world_->AxlePose();
  t.odometry_pose = firmware_.odometry();
  t.floor_from_odom = floor_from_odom_;
  t.path_length_m = path_length_m_;
  for (int i = 0; i < 2; ++i) {
    t.wheel_travel_m[i] = world_->wheel(i).travel_m;
    t.wheel_angle_rad[i] = world_->wheel(i).angle_rad;
  }
  t.counts = counts;
  truth_.push_back(t);
}

core::Pose2 RobotSimulation::TrueLedPose() const {
  return world_->AxlePose() * core::Pose2{config_.body.led_offset_x_m, config_.body.led_offset_y_m, 0.0};
}

FloorPoint3 RobotSimulation::LedPositionInFloor() const {
  const core::Pose2 led = TrueLedPose();
  return {led.x_m, led.y_m, config_.body.led_height_m};
}

std::vector<core::ReceivedLine> RobotSimulation::TakeArrivedLines() { return link_->TakeArrived(time_s_); }

std::optional<std::size_t> RobotSimulation::HoldingPoint() const {
  return driver_ ? driver_->HoldingPoint() : std::nullopt;
}

void RobotSimulation::PlaceAt(core::Pose2 pose_in_floor) {
  world_->Teleport(pose_in_floor);
  last_pose_ = pose_in_floor;
  imu_last_heading_rad_ = world_->heading_rad();
  imu_last_velocity_ = {0.0, 0.0, 0.0};
}

void RobotSimulation::ResetOdometry() {
  firmware_.ResetOdometry();
  floor_from_odom_ = world_->AxlePose();
}

std::vector<TruthSample> RobotSimulation::TakeTruth() {
  std::vector<TruthSample> out;
  out.swap(truth_);
  return out;
}

std::optional<core::DriftResult> ExactDrift(const std::vector<TruthSample>& truth, const core::DriftConfig& config,
                                            const core::AlignmentConfig& alignment_config, std::string* why) {
  if (truth.size() < 2) {
    if (why) *why = "fewer than 2 truth samples";
    return std::nullopt;
  }
  std::vector<double> t_s, heading;
  std::vector<core::Pose2> odometry, exact;
  std::vector<Eigen::Vector2d> exact_xy;
  for (const TruthSample& s : truth) {
    t_s.push_back(s.host_time_s);
    odometry.push_back(s.odometry_pose);
    exact.push_back(s.true_pose);
    exact_xy.emplace_back(s.true_pose.x_m, s.true_pose.y_m);
    heading.push_back(s.true_pose.theta_rad);
  }
  const auto alignment = core::AlignOdometry(t_s, odometry, exact_xy, heading, alignment_config, why);
  if (!alignment) return std::nullopt;
  std::vector<core::Pose2> aligned;
  for (const auto& p : odometry) aligned.push_back(alignment->floor_from_odom * p);
  return core::EvaluateDrift(t_s, exact, aligned, true, config);
}

}  // namespace navcal::sim
