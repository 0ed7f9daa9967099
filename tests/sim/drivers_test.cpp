#include "sim/robot/drivers.hpp"

#include <gtest/gtest.h>

namespace navcal::sim {
namespace {

// Runs a pure-pursuit driver at 50 Hz on a robot that stays where it is (held against a wall)
// until it throws; returns the time it threw at, or -1 if it never did within `max_s`.
double TimeItGivesUp(PurePursuitDriver& driver, const core::Pose2& stuck_at, double max_s, std::size_t* index) {
  for (double t = 0.0; t < max_s; t += 0.02) {
    try {
      driver.Update({t, stuck_at, stuck_at});
    } catch (const UnreachableWaypoint& e) {
      *index = e.index();
      return t;
    }
  }
  return -1.0;
}

TEST(PurePursuit, AnUnreachableWaypointEndsTheDriveInItsTime) {
  // Route (0.5, 0.5) -> (1.5, 0.5) -> (1.5, 1.0): the robot never leaves its start. The first leg
  // is 1 m at 0.25 m/s: its time is 2 x 4 s + 10 s = 18 s, then the drive fails naming waypoint 1
  // (the route's first point is where the robot stands, index 0).
  PurePursuitDriver driver({{0.5, 0.5}, {1.5, 0.5}, {1.5, 1.0}});
  std::size_t index = 99;
  const double t = TimeItGivesUp(driver, {0.5, 0.5, 0.0}, 3600.0, &index);
  EXPECT_NEAR(t, 18.0, 0.05);  // one control period
  EXPECT_EQ(index, 1u);
}

TEST(PurePursuit, TheWaypointIndexCountsTheRouteNotTheInsertedStart) {
  // The robot starts away from the route: the driver prepends its own start, which must not
  // shift the index it reports. Leg from (0, 0) to (0.3, 0.4): 0.5 m, 2 x 2 s + 10 s = 14 s.
  PurePursuitDriver driver({{0.3, 0.4}, {1.0, 0.4}});
  std::size_t index = 99;
  EXPECT_NEAR(TimeItGivesUp(driver, {0.0, 0.0, 0.0}, 3600.0, &index), 14.0, 0.05);
  EXPECT_EQ(index, 0u);
  try {
    PurePursuitDriver again({{0.3, 0.4}, {1.0, 0.4}});
    for (double s = 0.0; s < 20.0; s += 0.02) again.Update({s, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}});
    FAIL() << "no error";
  } catch (const UnreachableWaypoint& e) {
    EXPECT_STREQ(e.what(),
                 "route waypoint 0 (300, 400) mm not reached in 14.0 s (2.0 x its leg at 0.25 m/s + 10 s): can the "
                 "robot get there?");
  }
}

}  // namespace
}  // namespace navcal::sim
