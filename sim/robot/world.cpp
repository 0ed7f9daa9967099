#include "sim/robot/world.hpp"

#include <algorithm>
#include <cmath>

#include <box2d/box2d.h>

#include "sim/base/random.hpp"

namespace navcal::sim {
namespace {

constexpr double kGravity_m_s2 = 9.81;
constexpr int kTractionIterations = 8;

b2Vec2 Vec(double x, double y) { return {static_cast<float>(x), static_cast<float>(y)}; }

}  // namespace

struct PhysicsSpace::Impl {
  Impl() : world(b2Vec2(0.0f, 0.0f)) {}
  b2World world;
  b2Body* ground = nullptr;
};

PhysicsSpace::PhysicsSpace(const FloorConfig& floor) : impl_(std::make_unique<Impl>()) {
  b2BodyDef ground_def;
  impl_->ground = impl_->world.CreateBody(&ground_def);
  if (floor.walls) {
    // Four boxes 5 cm thick just outside the field [0, field_x] x [0, field_y].
    const double fx = floor.field_x_m, fy = floor.field_y_m, t = 0.05;
    const double boxes[4][4] = {{fx / 2, -t / 2, fx / 2 + t, t / 2},
                                {fx / 2, fy + t / 2, fx / 2 + t, t / 2},
                                {-t / 2, fy / 2, t / 2, fy / 2 + t},
                                {fx + t / 2, fy / 2, t / 2, fy / 2 + t}};
    for (const auto& b : boxes) {
      b2PolygonShape shape;
      shape.SetAsBox(static_cast<float>(b[2]), static_cast<float>(b[3]), Vec(b[0], b[1]), 0.0f);
      impl_->ground->CreateFixture(&shape, 0.0f);
    }
  }
}

PhysicsSpace::~PhysicsSpace() = default;

void PhysicsSpace::Step(double step_s) { impl_->world.Step(static_cast<float>(step_s), 8, 3); }

struct World::Impl {
  explicit Impl(std::uint64_t seed)
      : slip_left(seed, "floor.micro_slip_left"), slip_right(seed, "floor.micro_slip_right") {}
  b2World* world = nullptr;
  b2Body* chassis = nullptr;
  RandomStream slip_left;
  RandomStream slip_right;
  std::array<b2Vec2, 2> before{};  // the wheel contact points before the Box2D step
  b2Vec2 forward{1.0f, 0.0f};      // the heading before it
};

World::World(const RobotConfig& config, std::uint64_t master_seed, core::Pose2 start)
    : World(std::make_unique<PhysicsSpace>(config.floor), nullptr, config, master_seed, start) {}

World::World(PhysicsSpace& space, const RobotConfig& config, std::uint64_t master_seed, core::Pose2 start)
    : World(nullptr, &space, config, master_seed, start) {}

World::World(std::unique_ptr<PhysicsSpace> own_space, PhysicsSpace* space, const RobotConfig& config,
             std::uint64_t master_seed, core::Pose2 start)
    : own_space_(std::move(own_space)),
      space_(own_space_ ? own_space_.get() : space),
      impl_(std::make_unique<Impl>(master_seed)),
      config_(config),
      step_s_(config.step_s) {
  impl_->world = &space_->impl_->world;
  const WheelsConfig& w = config.wheels;
  const double mean_radius = w.radius_m * w.radius_scale;
  // E_d = D_R / D_L with the mean kept: r_L = 2 r / (E_d + 1), r_R = E_d r_L.
  wheels_[0].true_radius_m = 2.0 * mean_radius / (w.e_d + 1.0);
  wheels_[1].true_radius_m = wheels_[0].true_radius_m * w.e_d;
  inertia_wheel_ =
      w.inertia_kg_m2 + config.motor.rotor_inertia_kg_m2 * config.motor.gear_ratio * config.motor.gear_ratio;

  b2BodyDef body_def;
  body_def.type = b2_dynamicBody;
  body_def.position = Vec(start.x_m, start.y_m);
  body_def.angle = static_cast<float>(start.theta_rad);
  body_def.allowSleep = false;
  impl_->chassis = impl_->world->CreateBody(&body_def);
  b2PolygonShape box;
  const BodyConfig& b = config.body;
  // The body origin is the axle midpoint; the box centre sits axle_offset_x_m behind it.
  box.SetAsBox(static_cast<float>(b.length_m / 2), static_cast<float>(b.width_m / 2), Vec(-b.axle_offset_x_m, 0.0),
               0.0f);
  b2FixtureDef fixture;
  fixture.shape = &box;
  fixture.density = static_cast<float>(b.mass_kg / (b.length_m * b.width_m));
  fixture.friction = 0.3f;
  fixture.restitution = 0.1f;
  impl_->chassis->CreateFixture(&fixture);

  slip_phi_ = std::exp(-step_s_ / config.floor.micro_slip_tau_s);
  slip_step_sigma_ = config.floor.micro_slip_sigma * std::sqrt(1.0 - slip_phi_ * slip_phi_);
  heading_unwrapped_ = start.theta_rad;
  last_box2d_angle_ = impl_->chassis->GetAngle();
}

// The chassis leaves the shared floor with its robot; the floor of a robot alone goes with it.
World::~World() {
  impl_->world->DestroyBody(impl_->chassis);
  impl_.reset();
  own_space_.reset();
}

double World::MuAt(double x_m, double y_m) const {
  double mu = config_.floor.mu;
  for (const FloorRegion& r : config_.floor.regions) {
    if (x_m >= r.x_min_m && x_m <= r.x_max_m && y_m >= r.y_min_m && y_m <= r.y_max_m) mu = r.mu;
  }
  return mu;
}

// One step of the drive train, after iforce2d's "top-down car":
//  1. wheel spin: I_w dw/dt = tau_motor (explicit; the back-EMF damping is far inside stability);
//  2. traction: sequential impulses at each contact point drive the longitudinal slip
//     v_slip = w r_eff - v_contact . forward to zero, with effective mass
//     1 / (1/m + (r x f)^2 / I + r_eff^2 / I_w); the lateral velocity is removed the same way
//     (chassis only); the accumulated impulse of each wheel is clamped to the friction circle
//     mu N dt, so that wheels spin or skid on a slippery floor;
//  3. casters and rolling resistance as clamped impulses in the same loop (a b2FrictionJoint
//     would act after these impulses inside b2World::Step and leave a systematic slip of
//     F dt / m per step: 6 % of the turn rate in the curvature test);
//  4. Box2D integrates the chassis and resolves the walls.
// r_eff = r_true (1 + micro_slip): a Gauss-Markov process per wheel that stands for the tyre's
// random creep, the non-systematic error of odometry.
void World::Step(const std::array<double, 2>& wheel_torque_nm) {
  ApplyDriveTrain(wheel_torque_nm);
  space_->Step(step_s_);
  FinishStep();
}

void World::ApplyDriveTrain(const std::array<double, 2>& wheel_torque_nm) {
  b2Body* chassis = impl_->chassis;
  const double dt = step_s_;
  const double mass = chassis->GetMass();
  const b2Vec2 local_center = chassis->GetLocalCenter();
  // GetInertia() is about the body origin (the axle midpoint); the impulse maths needs it about the centre of mass.
  const double inertia = chassis->GetInertia() - mass * b2Dot(local_center, local_center);
  const double half_track = config_.wheels.track_m * config_.wheels.e_b / 2.0;
  const double normal_n = config_.body.mass_kg * kGravity_m_s2 * config_.body.wheel_load_share;

  if (config_.floor.micro_slip_sigma > 0.0) {
    micro_slip_[0] = slip_phi_ * micro_slip_[0] + slip_step_sigma_ * impl_->slip_left.Normal();
    micro_slip_[1] = slip_phi_ * micro_slip_[1] + slip_step_sigma_ * impl_->slip_right.Normal();
  }

  for (int i = 0; i < 2; ++i) wheels_[i].rate_rad_s += wheel_torque_nm[i] * dt / inertia_wheel_;

  const b2Vec2 forward = chassis->GetWorldVector(b2Vec2(1.0f, 0.0f));
  const b2Vec2 left = chassis->GetWorldVector(b2Vec2(0.0f, 1.0f));
  const b2Vec2 center = chassis->GetWorldCenter();
  std::array<b2Vec2, 2> contact{};
  std::array<double, 2> max_impulse{}, k_forward{}, k_lateral{}, radius{};
  std::array<double, 2> acc_forward{}, acc_lateral{};
  for (int i = 0; i < 2; ++i) {
    const double side = (i == 0) ? half_track : -half_track;
    contact[i] = chassis->GetWorldPoint(Vec(0.0, side));
    radius[i] = wheels_[i].true_radius_m * (1.0 + micro_slip_[i]);
    max_impulse[i] = MuAt(contact[i].x, contact[i].y) * normal_n * dt;
    const b2Vec2 arm = contact[i] - center;
    const double arm_f = b2Cross(arm, forward), arm_l = b2Cross(arm, left);
    k_forward[i] = 1.0 / (1.0 / mass + arm_f * arm_f / inertia + radius[i] * radius[i] / inertia_wheel_);
    k_lateral[i] = 1.0 / (1.0 / mass + arm_l * arm_l / inertia);
  }
  // Casters and rolling resistance: a force of c_rr m g against the motion of the axle midpoint
  // and a swivel torque against the turn, solved together with the wheels (so that the driven
  // wheels keep rolling without slip while they push against it).
  const b2Vec2 origin = chassis->GetPosition();
  double rolling = config_.floor.rolling_resistance;
  for (const FloorRegion& r : config_.floor.regions) {
    if (origin.x >= r.x_min_m && origin.x <= r.x_max_m && origin.y >= r.y_min_m && origin.y <= r.y_max_m) {
      rolling = r.rolling_resistance;
    }
  }
  const double resist_impulse = rolling * config_.body.mass_kg * kGravity_m_s2 * dt;
  const double resist_angular_impulse = resist_impulse * 0.25 * config_.body.length_m;
  double acc_rx = 0.0, acc_ry = 0.0, acc_rw = 0.0;
  for (int iteration = 0; iteration < kTractionIterations; ++iteration) {
    {
      const b2Vec2 v = chassis->GetLinearVelocityFromWorldPoint(origin);
      // Impulse that would stop the point (chassis mass only, a good enough estimate), clamped.
      double new_x = acc_rx - mass * v.x, new_y = acc_ry - mass * v.y;
      const double magnitude2 = new_x * new_x + new_y * new_y;  // std::hypot costs a fifth of the run time
      if (magnitude2 > resist_impulse * resist_impulse) {
        const double scale = resist_impulse / std::sqrt(magnitude2);
        new_x *= scale;
        new_y *= scale;
      }
      chassis->ApplyLinearImpulse(Vec(new_x - acc_rx, new_y - acc_ry), origin, true);
      acc_rx = new_x;
      acc_ry = new_y;
      const double new_w =
          std::clamp(acc_rw - inertia * chassis->GetAngularVelocity(), -resist_angular_impulse, resist_angular_impulse);
      chassis->ApplyAngularImpulse(static_cast<float>(new_w - acc_rw), true);
      acc_rw = new_w;
    }
    for (int i = 0; i < 2; ++i) {
      const b2Vec2 v = chassis->GetLinearVelocityFromWorldPoint(contact[i]);
      const double slip = wheels_[i].rate_rad_s * radius[i] - b2Dot(v, forward);
      const double lateral = b2Dot(v, left);
      double new_f = acc_forward[i] + k_forward[i] * slip;
      double new_l = acc_lateral[i] - k_lateral[i] * lateral;
      const double magnitude2 = new_f * new_f + new_l * new_l;
      if (magnitude2 > max_impulse[i] * max_impulse[i]) {
        const double scale = max_impulse[i] / std::sqrt(magnitude2);
        new_f *= scale;
        new_l *= scale;
      }
      const double d_f = new_f - acc_forward[i], d_l = new_l - acc_lateral[i];
      acc_forward[i] = new_f;
      acc_lateral[i] = new_l;
      chassis->ApplyLinearImpulse(Vec(d_f * forward.x + d_l * left.x, d_f * forward.y + d_l * left.y), contact[i],
                                  true);
      wheels_[i].rate_rad_s -= d_f * radius[i] / inertia_wheel_;
    }
  }

  for (int i = 0; i < 2; ++i) impl_->before[i] = contact[i];
  impl_->forward = forward;
}

void World::FinishStep() {
  const b2Body* chassis = impl_->chassis;
  const double dt = step_s_;
  const double half_track = config_.wheels.track_m * config_.wheels.e_b / 2.0;
  for (int i = 0; i < 2; ++i) {
    wheels_[i].angle_rad += wheels_[i].rate_rad_s * dt;
    const double side = (i == 0) ? half_track : -half_track;
    const b2Vec2 after = chassis->GetWorldPoint(Vec(0.0, side));
    wheels_[i].travel_m += b2Dot(after - impl_->before[i], impl_->forward);
  }
  const float angle = chassis->GetAngle();
  heading_unwrapped_ += core::WrapAngle(static_cast<double>(angle) - static_cast<double>(last_box2d_angle_));
  last_box2d_angle_ = angle;
}

core::Pose2 World::AxlePose() const {
  const b2Vec2 p = impl_->chassis->GetPosition();
  return {p.x, p.y, core::WrapAngle(heading_unwrapped_)};
}

double World::heading_rad() const { return heading_unwrapped_; }

std::array<double, 3> World::AxleVelocity() const {
  const b2Vec2 v = impl_->chassis->GetLinearVelocityFromWorldPoint(impl_->chassis->GetPosition());
  return {v.x, v.y, impl_->chassis->GetAngularVelocity()};
}

void World::Teleport(core::Pose2 pose) {
  impl_->chassis->SetTransform(Vec(pose.x_m, pose.y_m), static_cast<float>(pose.theta_rad));
  impl_->chassis->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
  impl_->chassis->SetAngularVelocity(0.0f);
  for (auto& w : wheels_) w.rate_rad_s = 0.0;
  heading_unwrapped_ = pose.theta_rad;
  last_box2d_angle_ = impl_->chassis->GetAngle();
}

}  // namespace navcal::sim
