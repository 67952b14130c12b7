// The DroneInterface state machine, driven through a fake backend that counts hook calls.
#include <gtest/gtest.h>

#include <functional>
#include <future>
#include <mavplan/drone.hpp>
#include <stdexcept>
#include <thread>
#include <vector>

namespace {

using mavplan::DroneInterface;
using mavplan::Odometry;
using mavplan::PlatformState;
using mavplan::VelocityCommand;

class FakeDrone : public DroneInterface {
 public:
  // What each hook returns.
  bool arm_ok = true, disarm_ok = true, takeoff_ok = true, land_ok = true, velocity_ok = true;
  // Runs inside the hook of that name (before it returns), if set.
  std::function<void()> in_arm, in_takeoff, in_land, in_emergency, in_velocity;

  int arm_calls = 0, disarm_calls = 0, takeoff_calls = 0, land_calls = 0, emergency_calls = 0,
      velocity_calls = 0;
  double last_altitude_m = 0.0;
  std::vector<VelocityCommand> commands;

  using DroneInterface::publishCloud;
  using DroneInterface::publishOdometry;

 protected:
  bool onArm() override {
    ++arm_calls;
    if (in_arm) in_arm();
    return arm_ok;
  }
  bool onDisarm() override {
    ++disarm_calls;
    return disarm_ok;
  }
  bool onTakeOff(double altitude_m) override {
    ++takeoff_calls;
    last_altitude_m = altitude_m;
    if (in_takeoff) in_takeoff();
    return takeoff_ok;
  }
  bool onLand() override {
    ++land_calls;
    if (in_land) in_land();
    return land_ok;
  }
  void onEmergencyStop() override {
    ++emergency_calls;
    if (in_emergency) in_emergency();
  }
  bool onSendVelocity(const VelocityCommand& command) override {
    ++velocity_calls;
    commands.push_back(command);
    if (in_velocity) in_velocity();
    return velocity_ok;
  }
};

// Brings a fresh drone into `target` through legal transitions.
void driveTo(FakeDrone& drone, PlatformState target) {
  switch (target) {
    case PlatformState::Disarmed:
      break;
    case PlatformState::Landed:
      ASSERT_TRUE(drone.arm());
      break;
    case PlatformState::Flying:
      ASSERT_TRUE(drone.arm());
      ASSERT_TRUE(drone.takeOff(2.0));
      break;
    case PlatformState::Emergency:
      drone.emergencyStop();
      break;
    default:
      FAIL() << "driveTo(" << mavplan::toString(target) << ") is not a resting state";
  }
  ASSERT_EQ(drone.state(), target);
}

TEST(PlatformState, ToStringNamesEveryState) {
  EXPECT_STREQ(mavplan::toString(PlatformState::Disarmed), "disarmed");
  EXPECT_STREQ(mavplan::toString(PlatformState::Landed), "landed");
  EXPECT_STREQ(mavplan::toString(PlatformState::TakingOff), "taking_off");
  EXPECT_STREQ(mavplan::toString(PlatformState::Flying), "flying");
  EXPECT_STREQ(mavplan::toString(PlatformState::Landing), "landing");
  EXPECT_STREQ(mavplan::toString(PlatformState::Emergency), "emergency");
}

TEST(Drone, StartsDisarmed) {
  FakeDrone drone;
  EXPECT_EQ(drone.state(), PlatformState::Disarmed);
}

TEST(Drone, FullFlightCycle) {
  FakeDrone drone;
  EXPECT_TRUE(drone.arm());
  EXPECT_EQ(drone.state(), PlatformState::Landed);
  EXPECT_TRUE(drone.takeOff(3.5));
  EXPECT_EQ(drone.state(), PlatformState::Flying);
  EXPECT_DOUBLE_EQ(drone.last_altitude_m, 3.5);
  VelocityCommand command;
  command.velocity_mps = mavplan::Vec3(1.0, 0.0, 0.5);
  command.yaw_rate_rps = 0.1;
  EXPECT_TRUE(drone.sendVelocity(command));
  ASSERT_EQ(drone.commands.size(), 1u);
  EXPECT_EQ(drone.commands[0].velocity_mps, command.velocity_mps);
  EXPECT_DOUBLE_EQ(drone.commands[0].yaw_rate_rps, 0.1);
  EXPECT_TRUE(drone.land());
  EXPECT_EQ(drone.state(), PlatformState::Landed);
  EXPECT_TRUE(drone.disarm());
  EXPECT_EQ(drone.state(), PlatformState::Disarmed);
  EXPECT_EQ(drone.arm_calls, 1);
  EXPECT_EQ(drone.takeoff_calls, 1);
  EXPECT_EQ(drone.velocity_calls, 1);
  EXPECT_EQ(drone.land_calls, 1);
  EXPECT_EQ(drone.disarm_calls, 1);
  EXPECT_EQ(drone.emergency_calls, 0);
}

TEST(Drone, IntermediateStatesAreVisibleToHooks) {
  FakeDrone drone;
  std::vector<PlatformState> seen;
  drone.in_arm = [&] { seen.push_back(drone.state()); };
  drone.in_takeoff = [&] { seen.push_back(drone.state()); };
  drone.in_land = [&] { seen.push_back(drone.state()); };
  driveTo(drone, PlatformState::Flying);
  ASSERT_TRUE(drone.land());
  EXPECT_EQ(seen, (std::vector<PlatformState>{PlatformState::Disarmed, PlatformState::TakingOff,
                                              PlatformState::Landing}));
}

// Every transition that is not allowed from a state is refused without calling the backend.
TEST(Drone, IllegalTransitionsAreRefusedWithoutCallingTheBackend) {
  for (PlatformState start :
       {PlatformState::Disarmed, PlatformState::Landed, PlatformState::Flying, PlatformState::Emergency}) {
    SCOPED_TRACE(mavplan::toString(start));
    FakeDrone drone;
    driveTo(drone, start);
    const int arm = drone.arm_calls, disarm = drone.disarm_calls, takeoff = drone.takeoff_calls,
              land = drone.land_calls;
    if (start != PlatformState::Disarmed) {
      EXPECT_FALSE(drone.arm());
      EXPECT_EQ(drone.state(), start);
    }
    if (start != PlatformState::Landed) {
      EXPECT_FALSE(drone.disarm());
      EXPECT_EQ(drone.state(), start);
      EXPECT_FALSE(drone.takeOff(2.0));
      EXPECT_EQ(drone.state(), start);
    }
    if (start != PlatformState::Flying) {
      EXPECT_FALSE(drone.land());
      EXPECT_EQ(drone.state(), start);
    }
    EXPECT_EQ(drone.arm_calls, arm);
    EXPECT_EQ(drone.disarm_calls, disarm);
    EXPECT_EQ(drone.takeoff_calls, takeoff);
    EXPECT_EQ(drone.land_calls, land);
  }
}

TEST(Drone, VelocityIsRefusedUnlessFlying) {
  for (PlatformState start : {PlatformState::Disarmed, PlatformState::Landed, PlatformState::Emergency}) {
    SCOPED_TRACE(mavplan::toString(start));
    FakeDrone drone;
    driveTo(drone, start);
    EXPECT_FALSE(drone.sendVelocity(VelocityCommand{}));
    EXPECT_EQ(drone.velocity_calls, 0);
    EXPECT_EQ(drone.state(), start);
  }
}

TEST(Drone, VelocityIsRefusedWhileTakingOffOrLanding) {
  FakeDrone drone;
  bool during_takeoff = true, during_landing = true;
  drone.in_takeoff = [&] { during_takeoff = drone.sendVelocity(VelocityCommand{}); };
  drone.in_land = [&] { during_landing = drone.sendVelocity(VelocityCommand{}); };
  driveTo(drone, PlatformState::Flying);
  ASSERT_TRUE(drone.land());
  EXPECT_FALSE(during_takeoff);
  EXPECT_FALSE(during_landing);
  EXPECT_EQ(drone.velocity_calls, 0);
}

TEST(Drone, BackendRefusingVelocityIsReported) {
  FakeDrone drone;
  driveTo(drone, PlatformState::Flying);
  drone.velocity_ok = false;
  EXPECT_FALSE(drone.sendVelocity(VelocityCommand{}));
  EXPECT_EQ(drone.velocity_calls, 1);
  EXPECT_EQ(drone.state(), PlatformState::Flying);
}

TEST(Drone, EmergencyStopFromEveryRestingState) {
  for (PlatformState start :
       {PlatformState::Disarmed, PlatformState::Landed, PlatformState::Flying, PlatformState::Emergency}) {
    SCOPED_TRACE(mavplan::toString(start));
    FakeDrone drone;
    driveTo(drone, start);
    const int before = drone.emergency_calls;
    drone.emergencyStop();
    EXPECT_EQ(drone.state(), PlatformState::Emergency);
    EXPECT_EQ(drone.emergency_calls, before + 1);  // the hook runs even when already stopped
  }
}

TEST(Drone, EmergencyStopDuringTakeOffWins) {
  FakeDrone drone;
  driveTo(drone, PlatformState::Landed);
  drone.in_takeoff = [&] { drone.emergencyStop(); };
  EXPECT_FALSE(drone.takeOff(2.0));
  EXPECT_EQ(drone.state(), PlatformState::Emergency);
  EXPECT_EQ(drone.emergency_calls, 1);
}

TEST(Drone, EmergencyStopDuringLandingWins) {
  FakeDrone drone;
  driveTo(drone, PlatformState::Flying);
  drone.in_land = [&] { drone.emergencyStop(); };
  EXPECT_FALSE(drone.land());
  EXPECT_EQ(drone.state(), PlatformState::Emergency);
}

TEST(Drone, EmergencyStopDuringArmWins) {
  FakeDrone drone;
  drone.in_arm = [&] { drone.emergencyStop(); };
  EXPECT_FALSE(drone.arm());
  EXPECT_EQ(drone.state(), PlatformState::Emergency);
}

TEST(Drone, EmergencyIsFinal) {
  FakeDrone drone;
  driveTo(drone, PlatformState::Emergency);
  EXPECT_FALSE(drone.arm());
  EXPECT_FALSE(drone.disarm());
  EXPECT_FALSE(drone.takeOff(1.0));
  EXPECT_FALSE(drone.land());
  EXPECT_EQ(drone.state(), PlatformState::Emergency);
}

TEST(Drone, FailingArmStaysDisarmed) {
  FakeDrone drone;
  drone.arm_ok = false;
  EXPECT_FALSE(drone.arm());
  EXPECT_EQ(drone.state(), PlatformState::Disarmed);
  EXPECT_EQ(drone.arm_calls, 1);
  drone.arm_ok = true;  // a refused transition can be retried
  EXPECT_TRUE(drone.arm());
  EXPECT_EQ(drone.state(), PlatformState::Landed);
}

TEST(Drone, FailingDisarmStaysLanded) {
  FakeDrone drone;
  driveTo(drone, PlatformState::Landed);
  drone.disarm_ok = false;
  EXPECT_FALSE(drone.disarm());
  EXPECT_EQ(drone.state(), PlatformState::Landed);
  EXPECT_EQ(drone.disarm_calls, 1);
}

TEST(Drone, FailingTakeOffReturnsToLanded) {
  FakeDrone drone;
  driveTo(drone, PlatformState::Landed);
  drone.takeoff_ok = false;
  EXPECT_FALSE(drone.takeOff(2.0));
  EXPECT_EQ(drone.state(), PlatformState::Landed);
  EXPECT_EQ(drone.takeoff_calls, 1);
  EXPECT_FALSE(drone.sendVelocity(VelocityCommand{}));
  drone.takeoff_ok = true;
  EXPECT_TRUE(drone.takeOff(2.0));
  EXPECT_EQ(drone.state(), PlatformState::Flying);
}

TEST(Drone, FailingLandStaysFlying) {
  FakeDrone drone;
  driveTo(drone, PlatformState::Flying);
  drone.land_ok = false;
  EXPECT_FALSE(drone.land());
  EXPECT_EQ(drone.state(), PlatformState::Flying);
  EXPECT_EQ(drone.land_calls, 1);
  EXPECT_TRUE(drone.sendVelocity(VelocityCommand{}));  // still commandable
}

TEST(Drone, ThrowingHookRestoresStateAndPropagates) {
  FakeDrone drone;
  driveTo(drone, PlatformState::Landed);
  drone.in_takeoff = [] { throw std::runtime_error("motor fault"); };
  EXPECT_THROW(drone.takeOff(2.0), std::runtime_error);
  EXPECT_EQ(drone.state(), PlatformState::Landed);
  drone.in_takeoff = nullptr;  // the state machine is usable again
  EXPECT_TRUE(drone.takeOff(2.0));
  EXPECT_EQ(drone.state(), PlatformState::Flying);
}

// A hook that starts another transition gets false, not a deadlock or a nested transition.
TEST(Drone, TransitionsDoNotNest) {
  FakeDrone drone;
  bool nested_arm = true, nested_disarm = true, nested_land = true;
  drone.in_arm = [&] {
    nested_arm = drone.arm();
    nested_disarm = drone.disarm();
  };
  drone.in_takeoff = [&] { nested_land = drone.land(); };
  driveTo(drone, PlatformState::Flying);
  EXPECT_FALSE(nested_arm);
  EXPECT_FALSE(nested_disarm);
  EXPECT_FALSE(nested_land);
  EXPECT_EQ(drone.arm_calls, 1);
  EXPECT_EQ(drone.land_calls, 0);
}

// A transition in progress on one thread refuses transitions from another thread, and the
// state stays readable meanwhile (hooks run without the state mutex).
TEST(Drone, ConcurrentTransitionIsRefusedWhileHookRuns) {
  FakeDrone drone;
  std::promise<void> entered, release;
  std::shared_future<void> released = release.get_future().share();
  drone.in_arm = [&] {
    entered.set_value();
    released.wait();
  };
  std::thread arming([&] { EXPECT_TRUE(drone.arm()); });
  entered.get_future().wait();
  EXPECT_EQ(drone.state(), PlatformState::Disarmed);
  EXPECT_FALSE(drone.arm());  // same transition from the same state: refused, not doubled
  EXPECT_FALSE(drone.disarm());
  EXPECT_FALSE(drone.takeOff(1.0));
  release.set_value();
  arming.join();
  EXPECT_EQ(drone.state(), PlatformState::Landed);
  EXPECT_EQ(drone.arm_calls, 1);
}

TEST(Drone, EmergencyFromAnotherThreadDuringTakeOff) {
  FakeDrone drone;
  driveTo(drone, PlatformState::Landed);
  std::promise<void> entered, release;
  std::shared_future<void> released = release.get_future().share();
  drone.in_takeoff = [&] {
    entered.set_value();
    released.wait();
  };
  bool took_off = true;
  std::thread flying([&] { took_off = drone.takeOff(5.0); });
  entered.get_future().wait();
  EXPECT_EQ(drone.state(), PlatformState::TakingOff);
  drone.emergencyStop();  // does not wait for the take-off hook
  EXPECT_EQ(drone.state(), PlatformState::Emergency);
  EXPECT_EQ(drone.emergency_calls, 1);
  release.set_value();
  flying.join();
  EXPECT_FALSE(took_off);
  EXPECT_EQ(drone.state(), PlatformState::Emergency);
}

TEST(Drone, PublishWithoutCallbacksDoesNothing) {
  FakeDrone drone;
  drone.publishCloud(mavplan::PointCloud{}, mavplan::Pose{});
  drone.publishOdometry(Odometry{});
}

TEST(Drone, PublishInvokesCallbacks) {
  FakeDrone drone;
  int clouds = 0, odometries = 0;
  drone.setCloudCallback([&](const mavplan::PointCloud& cloud, const mavplan::Pose& pose) {
    ++clouds;
    EXPECT_EQ(cloud.points.size(), 2u);
    EXPECT_DOUBLE_EQ(cloud.stamp_s, 1.5);
    EXPECT_DOUBLE_EQ(pose.position.z(), 2.0);
  });
  drone.setOdometryCallback([&](const Odometry& odometry) {
    ++odometries;
    EXPECT_DOUBLE_EQ(odometry.stamp_s, 2.5);
    EXPECT_DOUBLE_EQ(odometry.velocity_mps.x(), 1.0);
  });
  mavplan::PointCloud cloud;
  cloud.stamp_s = 1.5;
  cloud.points = {Eigen::Vector3f(1, 2, 3), Eigen::Vector3f(4, 5, 6)};
  mavplan::Pose pose;
  pose.position = mavplan::Vec3(0, 0, 2);
  drone.publishCloud(cloud, pose);
  Odometry odometry;
  odometry.stamp_s = 2.5;
  odometry.velocity_mps = mavplan::Vec3(1, 0, 0);
  drone.publishOdometry(odometry);
  EXPECT_EQ(clouds, 1);
  EXPECT_EQ(odometries, 1);
}

// Hooks may publish data, and callbacks may read the state, without deadlocking.
TEST(Drone, HooksCanPublishAndCallbacksCanReadState) {
  FakeDrone drone;
  std::vector<PlatformState> seen;
  drone.setOdometryCallback([&](const Odometry&) { seen.push_back(drone.state()); });
  drone.in_takeoff = [&] { drone.publishOdometry(Odometry{}); };
  drone.in_land = [&] { drone.publishOdometry(Odometry{}); };
  drone.in_emergency = [&] { drone.publishOdometry(Odometry{}); };
  driveTo(drone, PlatformState::Flying);
  ASSERT_TRUE(drone.land());
  drone.emergencyStop();
  EXPECT_EQ(seen, (std::vector<PlatformState>{PlatformState::TakingOff, PlatformState::Landing,
                                              PlatformState::Emergency}));
}

}  // namespace
