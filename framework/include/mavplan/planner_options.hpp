#pragma once
// How a planner instance runs (a registry entry's `termination:` and `smooth:`), apart from
// the machinery that uses them, so the registry's header stays light.

namespace mavplan {

// When a solve stops.
enum class Termination {
  FirstSolution,  // at the first exact solution, or at the time limit (the paper's setting)
  TimeLimit,      // keep improving until the time limit (anytime planners)
};

// What is done to a raw path (smoothing.hpp).
// BSpline: the paper's B-spline through the raw path. Shortcut: OMPL's shortcutting.
// ShortcutBSpline: string pulling first (greedy, then again along its own segments), then the
// B-spline through the pulled path (shorter; not the paper's pipeline).
enum class Smoothing { BSpline, Shortcut, ShortcutBSpline, None };
const char* toString(Smoothing smoothing);

}  // namespace mavplan
