#pragma once
// The executive's state machine as pure functions: what the estimator thread does in one cycle,
// decided from what it knows, with no threads, clocks, maps or I/O. The thread gathers the
// inputs, calls step(), carries out the command, and (when step() says so) runs the estimator
// and calls afterEstimator() on its update. Tested alone, transition by transition
// (tests/test_state_machine.cpp); framework/executive/README.md draws the states and events.
//
// One cycle, in order of precedence:
//   1. the mission timeout; the planner's answer (applied, or a failure: retry wait, back-off,
//      and after max_consecutive_failures the mission fails);
//   2. safety, whatever the state: a mover due -> evading; the fail-safe -> emergency_stop, which
//      escapes until clear; stale odometry or clouds -> hovering; a planner timeout -> a failure;
//      a back-off in progress;
//   3. the estimator (window, pops, conflict check), then the state's own handler: done, an
//      unreachable goal, a new request (-> replanning), hovering's resume, and whether to hold.
#include <mavplan/executive/executive.hpp>

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace mavplan::executive {

// What the machine remembers between cycles (owned by the estimator thread).
struct FsmMemory {
  ExecState state = ExecState::Following;
  // Fail-safe: escaping the nearest obstacle until it is 1.5 fail_safe_distance_m + 0.1 m away.
  // Usually state == EmergencyStop; a replan failure during the escape shows as hovering.
  bool escaping = false;
  double retry_at_s = -1e300;       // no new replan request before this (clock)
  double backoff_until_s = -1e300;  // backing off along the flown path until this (clock)
  int consecutive_failures = 0;
  double stale_since_s = -1e300;     // odometry or clouds stale since then (-1e300: not stale)
  double escaping_since_s = -1e300;  // the fail-safe escape began then
};

struct ReplanAnswer {
  bool applied = false;  // its path is the new T_online
  std::string failure;   // why not, when not applied
};

// What the estimator thread knows at the start of a cycle.
struct CycleInputs {
  double now_s = 0.0;
  bool mission_timed_out = false;
  std::optional<ReplanAnswer> answer;  // the planner answered the request in flight
  WatchdogVerdict verdict = WatchdogVerdict::Ok;
  double clearance_m = std::numeric_limits<double>::infinity();  // body to the nearest mapped obstacle
  bool has_odometry = false;
  // With motion awareness, a map and fresh odometry: the evasion check's verdict.
  std::optional<EvasionDecision> evasion;
  bool request_in_flight = false;  // after the answer, if any, was taken
};

enum class Command {
  None,       // send nothing new (the mission ended, or it failed this cycle)
  Hold,       // hold position
  Evade,      // fly away from the mover (CycleInputs::evasion's direction)
  Escape,     // back away from the nearest obstacle (the fail-safe)
  Backoff,    // back off along the flown path (after repeated failures)
  Consult,    // run the estimator, then afterEstimator()
  Follow,     // fly T_online (Decision::hold: with zero speed)
  Land,       // inputs lost past loss_timeout_s: land where it is (the mission has failed)
  Emergency,  // ... or stop the motors / hover by the autopilot's emergency (on_persistent_loss)
};
const char* toString(Command command);

struct FsmEvent {
  std::string type;  // "state" (from -> to: why) or "replan_failed"
  std::string detail;
};

struct Decision {
  FsmMemory next;
  std::vector<FsmEvent> events;  // in the order they happened
  std::size_t failures = 0;      // replan failures counted this cycle
  Command command = Command::None;
  bool may_request = false;             // Consult: the retry wait is over, a conflict may post a request
  bool abandon_request = false;         // the request in flight timed out: its answer will be ignored
  bool hold = false;                    // Follow: zero speed (replanning, or a conflict too close)
  std::optional<std::string> finished;  // the mission ended (next.state is Done or Failed): why
};

// Steps 1 and 2 of a cycle. A Done or Failed state yields Command::None.
Decision step(const FsmMemory& memory, const CycleInputs& in, const ExecutiveConfig& config);

// Step 3, after Command::Consult: `update` is what the estimator returned (a request it made
// has already been posted to the planner).
Decision afterEstimator(const FsmMemory& memory, const EstimatorUpdate& update, double now_s,
                        const ExecutiveConfig& config);

}  // namespace mavplan::executive
