#include <mavplan/executive/state_machine.hpp>

#include <algorithm>
#include <string>

namespace mavplan::executive {

const char* toString(Command command) {
  switch (command) {
    case Command::None:
      return "none";
    case Command::Hold:
      return "hold";
    case Command::Evade:
      return "evade";
    case Command::Escape:
      return "escape";
    case Command::Backoff:
      return "backoff";
    case Command::Consult:
      return "consult";
    case Command::Follow:
      return "follow";
    case Command::Land:
      return "land";
    case Command::Emergency:
      return "emergency";
  }
  return "unknown";
}

namespace {

bool ended(ExecState s) { return s == ExecState::Done || s == ExecState::Failed; }

// A decision being made: the memory it changes and the events it logs, in order.
struct Draft {
  const ExecutiveConfig& config;
  Decision d;

  Draft(const FsmMemory& memory, const ExecutiveConfig& c) : config(c) { d.next = memory; }
  ExecState state() const { return d.next.state; }

  void enter(ExecState to, const std::string& why) {
    const ExecState from = d.next.state;
    d.next.state = to;
    if (from != to)
      d.events.push_back(
          {"state", std::string(toString(from)) + " -> " + toString(to) + (why.empty() ? "" : ": " + why)});
  }
  void finish(ExecState to, const std::string& why) {
    enter(to, why);
    if (!d.finished) d.finished = why;
  }
  // A replan failed: wait before retrying, and every backoff_after_failures failures back off
  // along the flown path first (retrying from the same spot on the same map tends to fail the
  // same way: a start boxed in by the margin, a goal in a pocket).
  void failure(const std::string& why, double now_s) {
    FsmMemory& m = d.next;
    ++d.failures;
    ++m.consecutive_failures;
    m.retry_at_s = now_s + config.retry_delay_s;
    if (config.backoff_after_failures > 0 && m.consecutive_failures % config.backoff_after_failures == 0) {
      m.backoff_until_s = now_s + config.backoff_s;
      m.retry_at_s = std::max(m.retry_at_s, m.backoff_until_s);
    }
    d.events.push_back({"replan_failed", why});
    if (m.consecutive_failures >= config.max_consecutive_failures) {
      finish(ExecState::Failed,
             std::to_string(m.consecutive_failures) + " consecutive replan failures: " + why);
      return;
    }
    enter(ExecState::Hovering, why);
  }
  Decision done(Command command) {
    d.command = command;
    return std::move(d);
  }
};

// 1b. The planner's answer.
void takeAnswer(Draft& draft, const ReplanAnswer& answer, double now_s) {
  if (answer.applied) {
    draft.d.next.consecutive_failures = 0;
    if (draft.state() == ExecState::Replanning) draft.enter(ExecState::Following, "new T_online in use");
  } else {
    draft.failure("planner: " + (answer.failure.empty() ? std::string("no solution") : answer.failure),
                  now_s);
  }
}

// The fail-safe's exit: some room beyond the fail-safe distance (hysteresis).
bool clearAgain(const CycleInputs& in, const ExecutiveConfig& config) {
  return in.has_odometry && in.clearance_m >= escapeClearM(config);
}

// Hovering: resume once the retry wait is over and T_online is free.
void hoveringHandler(Draft& draft, const EstimatorUpdate& update, double now_s) {
  if (now_s >= draft.d.next.retry_at_s && !update.conflict) draft.enter(ExecState::Following, "resume");
}

}  // namespace

Decision step(const FsmMemory& memory, const CycleInputs& in, const ExecutiveConfig& config) {
  Draft draft(memory, config);
  if (ended(draft.state())) return draft.done(Command::None);
  if (in.mission_timed_out) {
    draft.finish(ExecState::Failed, "mission timeout");
    return draft.done(Command::None);
  }
  if (in.answer) takeAnswer(draft, *in.answer, in.now_s);
  if (draft.state() == ExecState::Failed) return draft.done(Command::None);

  // 2a. A mover closing in: evade. Before the fail-safe, which would otherwise stop the vehicle
  // (or back it away along its flown path) in front of the very mover whose points are in the
  // map next to the body.
  if (in.evasion) {
    if (in.evasion->evade) {
      if (draft.state() != ExecState::Evading)
        draft.enter(ExecState::Evading, "mover " + std::to_string(in.evasion->mover_id) + " due within " +
                                            std::to_string(in.evasion->predicted_gap_m) + " m in " +
                                            std::to_string(in.evasion->time_to_closest_s) + " s");
      draft.d.next.escaping = false;
      return draft.done(Command::Evade);
    }
    if (draft.state() == ExecState::Evading)
      draft.enter(in.request_in_flight ? ExecState::Replanning : ExecState::Following, "mover passed");
  }
  // 2b. The fail-safe: get clear of the mapped obstacles (safety.hpp: chooseEscape; hovering
  // next to a trunk would never clear, and a moving obstacle would hit a vehicle that only
  // hovers). Resume only with some room, through a replan from where it stopped.
  if (in.verdict == WatchdogVerdict::FailSafe) {
    if (draft.state() != ExecState::EmergencyStop)
      draft.enter(ExecState::EmergencyStop,
                  "obstacle " + std::to_string(in.clearance_m) + " m from the body");
    if (!draft.d.next.escaping) draft.d.next.escaping_since_s = in.now_s;
    draft.d.next.escaping = true;
  }
  if (draft.d.next.escaping) {
    if (draft.d.next.escaping_since_s == -1e300) draft.d.next.escaping_since_s = in.now_s;
    // An escape that cannot clear (boxed in, every way blocked) ends the mission instead of
    // hovering next to the obstacle until the mission timeout.
    if (!clearAgain(in, config) && in.now_s - draft.d.next.escaping_since_s > config.escape_timeout_s) {
      draft.finish(ExecState::Failed, "the fail-safe escape did not clear the obstacle within " +
                                          std::to_string(config.escape_timeout_s) + " s: hovering");
      return draft.done(Command::Hold);
    }
    if (!clearAgain(in, config))
      return draft.done(in.has_odometry && in.verdict != WatchdogVerdict::StaleOdometry ? Command::Escape
                                                                                        : Command::Hold);
    draft.d.next.escaping = false;
    draft.enter(ExecState::Hovering, "clear again");
  }
  // 2c. Stale inputs: hover (blind, or not knowing where it is); lost for loss_timeout_s:
  // land or emergency (on_persistent_loss). An odometry jump is hovered out, never a loss.
  const bool stale =
      in.verdict == WatchdogVerdict::StaleOdometry || in.verdict == WatchdogVerdict::StaleClouds;
  if (!stale) draft.d.next.stale_since_s = -1e300;
  if (stale || in.verdict == WatchdogVerdict::OdometryJump) {
    FsmMemory& m = draft.d.next;
    if (stale && m.stale_since_s == -1e300) m.stale_since_s = in.now_s;
    if (stale && config.on_persistent_loss != "hover" &&
        in.now_s - m.stale_since_s >= config.loss_timeout_s) {
      draft.finish(ExecState::Failed,
                   std::string(toString(in.verdict)) + " for " + std::to_string(in.now_s - m.stale_since_s) +
                       " s: " + (config.on_persistent_loss == "land" ? "landing" : "emergency stop"));
      return draft.done(config.on_persistent_loss == "land" ? Command::Land : Command::Emergency);
    }
    draft.enter(ExecState::Hovering, toString(in.verdict));
    return draft.done(Command::Hold);
  }
  // 2d. A planner past its deadline: its request is given up, a failure like any other.
  if (in.verdict == WatchdogVerdict::PlannerTimeout && in.request_in_flight) {
    draft.d.abandon_request = true;
    draft.failure("planner timeout", in.now_s);
    if (draft.state() == ExecState::Failed) return draft.done(Command::None);
  }
  if (in.now_s < draft.d.next.backoff_until_s) return draft.done(Command::Backoff);
  draft.d.may_request = in.now_s >= draft.d.next.retry_at_s;
  return draft.done(Command::Consult);
}

Decision afterEstimator(const FsmMemory& memory, const EstimatorUpdate& update, double now_s,
                        const ExecutiveConfig& config) {
  Draft draft(memory, config);
  if (update.done) {
    draft.finish(ExecState::Done, "goal reached");
    return draft.done(Command::Hold);
  }
  if (!update.error.empty()) {
    draft.failure(update.error, now_s);
    return draft.done(Command::Hold);
  }
  if (update.request) draft.enter(ExecState::Replanning, "conflict on T_online");
  if (draft.state() == ExecState::Hovering) hoveringHandler(draft, update, now_s);

  // Paper: zero velocity while a replan is in flight. keep_flying_while_replanning: keep flying
  // the old path while the conflict is further than keep_flying_min_distance_m ahead.
  const ExecState s = draft.state();
  const bool keep_flying = config.keep_flying_while_replanning;
  bool hold = s == ExecState::Hovering || s == ExecState::EmergencyStop;
  if (update.conflict)
    hold = hold || !(keep_flying && update.conflict_distance_m > config.keep_flying_min_distance_m);
  if (s == ExecState::Replanning && !keep_flying) hold = true;
  draft.d.hold = hold;
  return draft.done(Command::Follow);
}

}  // namespace mavplan::executive
