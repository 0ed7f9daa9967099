#include "sim/robot/robot_group.hpp"

#include <algorithm>

#include "core/base/error.hpp"
#include "sim/base/random.hpp"

namespace navcal::sim {

RobotGroup::RobotGroup(const std::vector<GroupRobot>& robots, std::uint64_t master_seed, bool shared_link) {
  if (robots.empty()) throw core::InputError("robot group: no robots");
  step_s_ = robots.front().config.step_s;
  space_ = std::make_unique<PhysicsSpace>(robots.front().config.floor);
  if (shared_link) shared_radio_ = std::make_unique<RadioLink>(robots.front().config.radio, master_seed);
  for (std::size_t k = 0; k < robots.size(); ++k) {
    if (robots[k].config.step_s != step_s_)
      throw core::InputError("robot group: robot " + std::to_string(k) + " has another step_s than robot 0");
    robots_.push_back(std::make_unique<RobotSimulation>(robots[k].config, RobotSeed(master_seed, static_cast<int>(k)),
                                                        robots[k].start_in_floor, *space_, shared_radio_.get()));
  }
}

RobotGroup::~RobotGroup() = default;

void RobotGroup::Step() {
  for (auto& r : robots_) r->BeginStep();
  space_->Step(step_s_);
  for (auto& r : robots_) r->EndStep();
}

std::vector<core::ReceivedLine> RobotGroup::TakeArrivedLines() {
  if (shared_radio_) return shared_radio_->TakeArrived(time_s());
  std::vector<core::ReceivedLine> lines;
  for (auto& r : robots_) {
    std::vector<core::ReceivedLine> mine = r->TakeArrivedLines();
    lines.insert(lines.end(), std::make_move_iterator(mine.begin()), std::make_move_iterator(mine.end()));
  }
  std::stable_sort(lines.begin(), lines.end(), [](const core::ReceivedLine& a, const core::ReceivedLine& b) {
    return a.host_time_s < b.host_time_s;
  });
  return lines;
}

std::optional<RadioStats> RobotGroup::shared_radio_stats() const {
  if (!shared_radio_) return std::nullopt;
  return shared_radio_->stats();
}

}  // namespace navcal::sim
