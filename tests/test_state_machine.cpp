// The executive's state machine alone (state_machine.hpp): every transition, from inputs to
// decision, with no threads, clocks or maps.
#include <mavplan/executive/state_machine.hpp>

#include <gtest/gtest.h>

#include <string>

using namespace mavplan;
using namespace mavplan::executive;

namespace {

ExecutiveConfig config() {
  ExecutiveConfig c;
  c.retry_delay_s = 0.5;
  c.backoff_after_failures = 3;
  c.backoff_s = 1.5;
  c.max_consecutive_failures = 5;
  c.fail_safe_distance_m = 0.2;
  return c;
}

FsmMemory in(ExecState s) {
  FsmMemory m;
  m.state = s;
  return m;
}

CycleInputs fine(double now_s = 10.0) {
  CycleInputs i;
  i.now_s = now_s;
  i.has_odometry = true;
  i.clearance_m = 5.0;
  return i;
}

EstimatorUpdate quiet() { return EstimatorUpdate{}; }

EstimatorUpdate conflictAhead(double distance_m, bool with_request) {
  EstimatorUpdate u;
  u.conflict = true;
  u.conflict_distance_m = distance_m;
  if (with_request) u.request = ReplanRequest{};
  return u;
}

EvasionDecision moverDue() {
  EvasionDecision e;
  e.evade = true;
  e.direction = Vec3::UnitY();
  e.mover_id = 4;
  return e;
}

// The "state" events' targets, in order.
std::string transitions(const Decision& d) {
  std::string out;
  for (const FsmEvent& e : d.events)
    if (e.type == "state") out += (out.empty() ? "" : " | ") + e.detail;
  return out;
}

}  // namespace

TEST(StateMachine, FollowingWithNothingWrongConsultsTheEstimatorAndFlies) {
  const Decision d = step(in(ExecState::Following), fine(), config());
  EXPECT_EQ(d.command, Command::Consult);
  EXPECT_TRUE(d.may_request);
  EXPECT_TRUE(d.events.empty());
  const Decision a = afterEstimator(d.next, quiet(), 10.0, config());
  EXPECT_EQ(a.command, Command::Follow);
  EXPECT_FALSE(a.hold);
  EXPECT_EQ(a.next.state, ExecState::Following);
}

TEST(StateMachine, DoneAndFailedDoNothing) {
  for (ExecState s : {ExecState::Done, ExecState::Failed}) {
    CycleInputs i = fine();
    i.mission_timed_out = true;
    i.verdict = WatchdogVerdict::FailSafe;
    const Decision d = step(in(s), i, config());
    EXPECT_EQ(d.command, Command::None);
    EXPECT_TRUE(d.events.empty());
    EXPECT_EQ(d.next.state, s);
  }
}

TEST(StateMachine, MissionTimeoutFailsTheMission) {
  CycleInputs i = fine();
  i.mission_timed_out = true;
  const Decision d = step(in(ExecState::Replanning), i, config());
  EXPECT_EQ(d.next.state, ExecState::Failed);
  ASSERT_TRUE(d.finished.has_value());
  EXPECT_EQ(*d.finished, "mission timeout");
  EXPECT_EQ(d.command, Command::None);
}

TEST(StateMachine, ConflictWithARequestGoesReplanningAndHolds) {
  const Decision a = afterEstimator(in(ExecState::Following), conflictAhead(3.0, true), 10.0, config());
  EXPECT_EQ(a.next.state, ExecState::Replanning);
  EXPECT_EQ(transitions(a), "following -> replanning: conflict on T_online");
  EXPECT_EQ(a.command, Command::Follow);
  EXPECT_TRUE(a.hold);  // the paper: zero velocity while replanning
}

TEST(StateMachine, KeepFlyingWhileReplanningHoldsOnlyForAConflictClose) {
  ExecutiveConfig c = config();
  c.keep_flying_while_replanning = true;
  c.keep_flying_min_distance_m = 2.5;
  EXPECT_FALSE(afterEstimator(in(ExecState::Following), conflictAhead(3.0, true), 10.0, c).hold);
  EXPECT_TRUE(afterEstimator(in(ExecState::Replanning), conflictAhead(2.0, false), 10.0, c).hold);
  EXPECT_FALSE(afterEstimator(in(ExecState::Replanning), quiet(), 10.0, c).hold);
}

TEST(StateMachine, AnAppliedReplanReturnsToFollowingAndClearsTheFailures) {
  FsmMemory m = in(ExecState::Replanning);
  m.consecutive_failures = 2;
  CycleInputs i = fine();
  i.answer = ReplanAnswer{true, ""};
  const Decision d = step(m, i, config());
  EXPECT_EQ(d.next.state, ExecState::Following);
  EXPECT_EQ(transitions(d), "replanning -> following: new T_online in use");
  EXPECT_EQ(d.next.consecutive_failures, 0);
  EXPECT_EQ(d.command, Command::Consult);
}

TEST(StateMachine, AFailedReplanHoversAndWaitsBeforeRetrying) {
  CycleInputs i = fine(10.0);
  i.answer = ReplanAnswer{false, "Timeout"};
  const Decision d = step(in(ExecState::Replanning), i, config());
  EXPECT_EQ(d.next.state, ExecState::Hovering);
  EXPECT_EQ(d.failures, 1u);
  ASSERT_EQ(d.events.size(), 2u);
  EXPECT_EQ(d.events[0].type, "replan_failed");
  EXPECT_EQ(d.events[0].detail, "planner: Timeout");
  EXPECT_NEAR(d.next.retry_at_s, 10.5, 1e-12);
  EXPECT_EQ(d.command, Command::Consult);
  EXPECT_FALSE(d.may_request);  // the retry waits
  // Still waiting: hovering holds even with T_online free.
  const Decision a = afterEstimator(d.next, quiet(), 10.2, config());
  EXPECT_EQ(a.next.state, ExecState::Hovering);
  EXPECT_TRUE(a.hold);
  // The wait is over and T_online is free: resume. Blocked: stay.
  EXPECT_EQ(afterEstimator(d.next, quiet(), 10.6, config()).next.state, ExecState::Following);
  EXPECT_EQ(afterEstimator(d.next, conflictAhead(2.0, false), 10.6, config()).next.state,
            ExecState::Hovering);
  // The wait is over and the conflict is still there: a new request.
  const Decision retry = step(d.next, fine(10.6), config());
  EXPECT_TRUE(retry.may_request);
  EXPECT_EQ(afterEstimator(retry.next, conflictAhead(2.0, true), 10.6, config()).next.state,
            ExecState::Replanning);
}

TEST(StateMachine, EveryThirdFailureBacksOffAlongTheFlownPath) {
  FsmMemory m = in(ExecState::Replanning);
  m.consecutive_failures = 2;
  CycleInputs i = fine(10.0);
  i.answer = ReplanAnswer{false, ""};
  const Decision d = step(m, i, config());
  EXPECT_EQ(d.events[0].detail, "planner: no solution");
  EXPECT_NEAR(d.next.backoff_until_s, 11.5, 1e-12);
  EXPECT_NEAR(d.next.retry_at_s, 11.5, 1e-12);  // not before the back-off ends
  EXPECT_EQ(d.command, Command::Backoff);
  EXPECT_EQ(step(d.next, fine(11.0), config()).command, Command::Backoff);
  EXPECT_EQ(step(d.next, fine(11.6), config()).command, Command::Consult);
}

TEST(StateMachine, TooManyConsecutiveFailuresFailTheMission) {
  FsmMemory m = in(ExecState::Replanning);
  m.consecutive_failures = 4;
  CycleInputs i = fine();
  i.answer = ReplanAnswer{false, "Timeout"};
  const Decision d = step(m, i, config());
  EXPECT_EQ(d.next.state, ExecState::Failed);
  ASSERT_TRUE(d.finished.has_value());
  EXPECT_EQ(*d.finished, "5 consecutive replan failures: planner: Timeout");
  EXPECT_EQ(d.command, Command::None);
}

TEST(StateMachine, AnUnreachableGoalIsAFailureAndHolds) {
  EstimatorUpdate u;
  u.error = "goal blocked";
  const Decision a = afterEstimator(in(ExecState::Following), u, 10.0, config());
  EXPECT_EQ(a.next.state, ExecState::Hovering);
  EXPECT_EQ(a.failures, 1u);
  EXPECT_EQ(a.command, Command::Hold);
}

TEST(StateMachine, TheGoalEndsTheMission) {
  EstimatorUpdate u;
  u.done = true;
  u.request = ReplanRequest{};  // ignored: the mission is over
  const Decision a = afterEstimator(in(ExecState::Following), u, 10.0, config());
  EXPECT_EQ(a.next.state, ExecState::Done);
  ASSERT_TRUE(a.finished.has_value());
  EXPECT_EQ(*a.finished, "goal reached");
  EXPECT_EQ(a.command, Command::Hold);
}

TEST(StateMachine, AMoverDueIsEvadedFromAnyFlyingStateAndBeforeTheFailSafe) {
  for (ExecState s :
       {ExecState::Following, ExecState::Replanning, ExecState::Hovering, ExecState::EmergencyStop}) {
    FsmMemory m = in(s);
    m.escaping = s == ExecState::EmergencyStop;
    CycleInputs i = fine();
    i.evasion = moverDue();
    i.verdict = WatchdogVerdict::FailSafe;  // its points next to the body
    const Decision d = step(m, i, config());
    EXPECT_EQ(d.next.state, ExecState::Evading) << toString(s);
    EXPECT_EQ(d.command, Command::Evade);
    EXPECT_FALSE(d.next.escaping);
  }
  // Already evading: no new transition.
  CycleInputs i = fine();
  i.evasion = moverDue();
  EXPECT_TRUE(step(in(ExecState::Evading), i, config()).events.empty());
}

TEST(StateMachine, WhenTheMoverHasPassedEvadingReturnsToWhatItWasDoing) {
  CycleInputs i = fine();
  i.evasion = EvasionDecision{};  // checked, nothing due
  Decision d = step(in(ExecState::Evading), i, config());
  EXPECT_EQ(transitions(d), "evading -> following: mover passed");
  EXPECT_EQ(d.command, Command::Consult);
  i.request_in_flight = true;
  EXPECT_EQ(step(in(ExecState::Evading), i, config()).next.state, ExecState::Replanning);
  // Not checked this cycle (no map snapshot yet): stays evading.
  CycleInputs unchecked = fine();
  EXPECT_EQ(step(in(ExecState::Evading), unchecked, config()).next.state, ExecState::Evading);
}

TEST(StateMachine, TheFailSafeStopsThenEscapesUntilClearThenHovers) {
  CycleInputs i = fine();
  i.verdict = WatchdogVerdict::FailSafe;
  i.clearance_m = 0.1;
  Decision d = step(in(ExecState::Following), i, config());
  EXPECT_EQ(d.next.state, ExecState::EmergencyStop);
  EXPECT_TRUE(d.next.escaping);
  EXPECT_EQ(d.command, Command::Escape);
  // Past the fail-safe distance but inside the hysteresis (1.5 * 0.2 + 0.1 = 0.4 m): still escaping.
  CycleInputs closer = fine();
  closer.clearance_m = 0.35;
  d = step(d.next, closer, config());
  EXPECT_EQ(d.next.state, ExecState::EmergencyStop);
  EXPECT_EQ(d.command, Command::Escape);
  // Clear: hover, and go on through the estimator (a replan from where it stopped).
  CycleInputs clear = fine();
  clear.clearance_m = 0.45;
  d = step(d.next, clear, config());
  EXPECT_EQ(transitions(d), "emergency_stop -> hovering: clear again");
  EXPECT_FALSE(d.next.escaping);
  EXPECT_EQ(d.command, Command::Consult);
}

TEST(StateMachine, EscapingWithoutOdometryHolds) {
  FsmMemory m = in(ExecState::EmergencyStop);
  m.escaping = true;
  CycleInputs i = fine();
  i.has_odometry = false;
  i.verdict = WatchdogVerdict::StaleOdometry;
  const Decision d = step(m, i, config());
  EXPECT_EQ(d.command, Command::Hold);
  EXPECT_EQ(d.next.state, ExecState::EmergencyStop);
}

TEST(StateMachine, StaleInputsHover) {
  for (WatchdogVerdict v : {WatchdogVerdict::StaleOdometry, WatchdogVerdict::StaleClouds}) {
    CycleInputs i = fine();
    i.verdict = v;
    const Decision d = step(in(ExecState::Following), i, config());
    EXPECT_EQ(d.next.state, ExecState::Hovering);
    EXPECT_EQ(transitions(d), std::string("following -> hovering: ") + toString(v));
    EXPECT_EQ(d.command, Command::Hold);
  }
}

TEST(StateMachine, APlannerPastItsDeadlineIsGivenUpAsAFailure) {
  CycleInputs i = fine(10.0);
  i.verdict = WatchdogVerdict::PlannerTimeout;
  i.request_in_flight = true;
  const Decision d = step(in(ExecState::Replanning), i, config());
  EXPECT_TRUE(d.abandon_request);
  EXPECT_EQ(d.next.state, ExecState::Hovering);
  EXPECT_EQ(d.events.front().detail, "planner timeout");
  EXPECT_EQ(d.command, Command::Consult);
  // Nothing in flight: nothing to give up.
  i.request_in_flight = false;
  EXPECT_FALSE(step(in(ExecState::Following), i, config()).abandon_request);
}

namespace {

TEST(StateMachine, InputsLostPastTheLossTimeoutLandOrHandOverAsConfigured) {
  ExecutiveConfig c = config();
  c.loss_timeout_s = 3.0;
  CycleInputs stale = fine(10.0);
  stale.verdict = WatchdogVerdict::StaleClouds;
  Decision first = step(in(ExecState::Following), stale, c);
  EXPECT_EQ(first.command, Command::Hold);
  EXPECT_DOUBLE_EQ(first.next.stale_since_s, 10.0);
  stale.now_s = 12.9;
  EXPECT_EQ(step(first.next, stale, c).command, Command::Hold);  // not yet
  stale.now_s = 13.0;
  const Decision lost = step(first.next, stale, c);
  EXPECT_EQ(lost.command, Command::Land);
  EXPECT_EQ(lost.next.state, ExecState::Failed);
  ASSERT_TRUE(lost.finished);
  EXPECT_NE(lost.finished->find("stale_clouds for 3"), std::string::npos) << *lost.finished;
  c.on_persistent_loss = "emergency";
  EXPECT_EQ(step(first.next, stale, c).command, Command::Emergency);
  c.on_persistent_loss = "hover";
  EXPECT_EQ(step(first.next, stale, c).command, Command::Hold);
  // A fresh cycle in between restarts the count.
  const Decision back = step(first.next, fine(12.0), c);
  EXPECT_EQ(back.next.stale_since_s, -1e300);
}

TEST(StateMachine, AnOdometryJumpIsHoveredOutAndNeverCountsAsALoss) {
  ExecutiveConfig c = config();
  c.loss_timeout_s = 1.0;
  CycleInputs jump = fine(10.0);
  jump.verdict = WatchdogVerdict::OdometryJump;
  const Decision d = step(in(ExecState::Following), jump, c);
  EXPECT_EQ(d.command, Command::Hold);
  EXPECT_EQ(d.next.state, ExecState::Hovering);
  jump.now_s = 20.0;
  EXPECT_EQ(step(d.next, jump, c).command, Command::Hold);
}

}  // namespace

namespace {

TEST(StateMachine, AnEscapeThatCannotClearEndsTheMissionHovering) {
  ExecutiveConfig c = config();
  c.escape_timeout_s = 30.0;
  CycleInputs close = fine(10.0);
  close.verdict = WatchdogVerdict::FailSafe;
  close.clearance_m = 0.1;
  const Decision first = step(in(ExecState::Following), close, c);
  EXPECT_EQ(first.command, Command::Escape);
  EXPECT_DOUBLE_EQ(first.next.escaping_since_s, 10.0);
  CycleInputs still = fine(39.0);
  still.clearance_m = 0.15;
  EXPECT_EQ(step(first.next, still, c).command, Command::Escape);  // 29 s: still trying
  still.now_s = 40.5;
  const Decision stuck = step(first.next, still, c);
  EXPECT_EQ(stuck.command, Command::Hold);
  EXPECT_EQ(stuck.next.state, ExecState::Failed);
  ASSERT_TRUE(stuck.finished);
  EXPECT_NE(stuck.finished->find("did not clear the obstacle within 30"), std::string::npos);
}

}  // namespace
