#!/usr/bin/env python3
"""Per-family table of a mission campaign (`mavplan bench`, kind: mission; issue 15's targets):
flights, at the goal, collisions, min clearance, the longest hold, replans, replan latency p99
(the worst flight's, and pooled), cross-track max, and every flight that misses a target with
why. Reads DIR/results.csv and DIR/runs/*/{summary,row}.json, events.csv.

  tools/campaign_table.py runs/campaign > docs/campaign/table.md
  tools/campaign_table.py --lock-step runs/campaign-ls   # a lock-step campaign: no latency target

A lock-step campaign's latencies are wall times of synchronous calls between simulated events,
not real-time replan latencies (docs/lock_step.md): --lock-step leaves them out of the table and
of the targets.

A hold is a stretch after take-off in which the vehicle is held (states replanning, hovering,
emergency_stop) rather than following or evading: with keep_flying_while_replanning false it
waits at zero velocity while a replan is in flight. Targets: 0 collisions, >= 99 % at the goal,
no hold over 2 s, every flight's replan latency p99 < 20 ms.
"""
import csv
import glob
import json
import os
import statistics
import sys

HELD = {"replanning", "hovering", "emergency_stop"}


def longest_hold(events_csv):
    longest, since = 0.0, None
    with open(events_csv, newline="") as f:
        for row in csv.DictReader(f):
            if row["type"] != "state":
                continue
            t = float(row["t_s"])
            change = row["detail"].split(":")[0]
            if "->" not in change:
                continue
            new = change.split("->")[1].strip()
            if since is not None:
                longest = max(longest, t - since)
                since = None
            if new in HELD:
                since = t
    return longest


def median_of(values):
    values = [v for v in values if isinstance(v, (int, float))]
    return statistics.median(values) if values else float("nan")


def prediction_cells(flights):
    """Median over the family's flights of each flight's prediction error p50 (the tracker's
    predicted displacement against the simulator's truth, summary.json prediction_error_m): while
    the true motion stays smooth, and over every sample (line movers turning back at their ends
    and zig-zag corners included); "-" without movers."""
    scored = [f["prediction"] for f in flights if f["prediction"] and f["prediction"]["1s"]["count"]]
    if not scored:
        return "- | - | -"
    def p50s(pick):
        return " / ".join(f"{median_of(pick(p)[h]['p50'] for p in scored):.2f}" for h in ("1s", "2s", "3s"))
    phantoms = median_of(p["phantom_tracks"] for p in scored)
    return f"{p50s(lambda p: p['steady'])} | {p50s(lambda p: p)} | {phantoms:.0f}"


def pct(values, q):  # nearest rank
    v = sorted(values)
    if not v:
        return float("nan")
    k = max(1, int(-(-q * len(v) // 1)))
    return v[min(k, len(v)) - 1]


def main():
    args = sys.argv[1:]
    lock_step = "--lock-step" in args
    args = [a for a in args if a != "--lock-step"]
    if len(args) != 1:
        sys.exit(__doc__)
    root = args[0]
    families = {}
    for run in sorted(glob.glob(os.path.join(root, "runs", "*"))):
        try:
            row = json.load(open(os.path.join(run, "row.json")))
        except (OSError, ValueError):
            continue
        summary = {}
        if os.path.exists(os.path.join(run, "summary.json")):
            summary = json.load(open(os.path.join(run, "summary.json")))
        events = os.path.join(run, "events.csv")
        latencies = []
        if os.path.exists(events):
            with open(events, newline="") as f:
                latencies = [float(r["latency_ms"]) for r in csv.DictReader(f) if r["type"] == "replan" and r["latency_ms"]]
        flight = {
            "run": os.path.relpath(run, root),
            "seed": row["seed"],
            "goal": bool(row.get("reached_goal")),
            "collisions": int(row.get("collisions") or 0),
            "clearance": row.get("min_clearance_m"),
            "hold": longest_hold(events) if os.path.exists(events) else float("nan"),
            "replans": int(row.get("replans") or 0),
            "p99": row.get("replan_latency_p99_ms") or 0.0,
            "latencies": latencies,
            "cross_track": (summary.get("cross_track_m") or {}).get("max"),
            "prediction": summary.get("prediction_error_m"),
            "failure": row.get("failure", ""),
        }
        families.setdefault(row["mission"], []).append(flight)
    if not families:
        sys.exit("no flights under " + root)

    latency_head = "" if lock_step else " latency p99: worst flight / pooled (ms) |"
    print("| family | flights | at goal | collisions | min clearance (m) | longest hold (s) | replans (median) |"
          + latency_head + " cross-track max, median (m) | prediction error p50 at 1 / 2 / 3 s, smooth motion (m) | the same, every sample (m) | phantom tracks (median) |")
    print("|---|---:|---:|---:|---:|---:|---:|" + ("" if lock_step else "---|") + "---:|---:|---:|---:|")
    misses = []
    total = goal = collided = 0
    for name, flights in sorted(families.items()):
        n = len(flights)
        total += n
        g = sum(f["goal"] for f in flights)
        goal += g
        c = sum(f["collisions"] > 0 for f in flights)
        collided += c
        clear = [f["clearance"] for f in flights if isinstance(f["clearance"], (int, float))]
        pooled = [x for f in flights for x in f["latencies"]]
        xt = [f["cross_track"] for f in flights if isinstance(f["cross_track"], (int, float))]
        latency = "" if lock_step else f" {max(f['p99'] for f in flights):.1f} / {pct(pooled, 0.99):.1f} |"
        print(f"| {name} | {n} | {g}/{n} | {c} | {min(clear):.2f} | {max(f['hold'] for f in flights):.2f} | "
              f"{statistics.median(f['replans'] for f in flights):.0f} |{latency} "
              f"{statistics.median(xt) if xt else float('nan'):.2f} | {prediction_cells(flights)} |")
        for f in flights:
            why = []
            if not f["goal"]:
                why.append("not at the goal" + (f" ({f['failure']})" if f["failure"] else ""))
            if f["collisions"]:
                why.append(f"{f['collisions']} collision(s)")
            if f["hold"] > 2.0:
                why.append(f"held {f['hold']:.2f} s")
            if f["p99"] >= 20.0 and not lock_step:
                why.append(f"replan p99 {f['p99']:.0f} ms")
            if why:
                misses.append((name, f, why))
    print(f"\nIn all: {total} flights, {goal} at the goal ({100.0 * goal / total:.1f} %), {collided} with a collision, "
          f"{len(misses)} missing a target.\n")
    if misses:
        print("| family | seed | flight | what |\n|---|---:|---|---|")
        for name, f, why in misses:
            print(f"| {name} | {f['seed']} | `{f['run']}/flight.svg` | {'; '.join(why)} |")


if __name__ == "__main__":
    main()
