#!/usr/bin/env python3
"""Replan latency pooled over every flight of a mission sweep (`mavplan bench`, kind: mission):
the percentiles over all replans of all flights together (the sweep's summary.md gives per-flight
percentiles and the worst flight's p99 instead). Reads runs/*/events.csv.

  tools/replan_latency.py docs/bench/missions_forest_moving
"""
import csv
import glob
import os
import sys


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    latencies, planner, flights = [], [], 0
    for path in sorted(glob.glob(os.path.join(sys.argv[1], "runs", "*", "events.csv"))):
        flights += 1
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                if row["type"] == "replan" and row["latency_ms"]:
                    latencies.append(float(row["latency_ms"]))
                    if row["planner_time_ms"]:
                        planner.append(float(row["planner_time_ms"]))
    if not latencies:
        sys.exit("no replans under " + sys.argv[1])

    def pct(values, q):  # nearest rank
        v = sorted(values)
        return v[min(len(v) - 1, max(0, int(-(-q * len(v) // 1)) - 1))]

    print("| flights | replans | latency ms p50 / p90 / p99 / max | planner time ms p50 / p99 |")
    print("|---:|---:|---|---|")
    print("| {} | {} | {:.2f} / {:.2f} / {:.2f} / {:.2f} | {:.2f} / {:.2f} |".format(
        flights, len(latencies), pct(latencies, 0.5), pct(latencies, 0.9), pct(latencies, 0.99),
        max(latencies), pct(planner, 0.5) if planner else float("nan"),
        pct(planner, 0.99) if planner else float("nan")))


if __name__ == "__main__":
    main()
