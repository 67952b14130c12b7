#!/usr/bin/env python3
"""The table of docs/bench/voxel/scaling: median solve time over solved runs (ms) and the share of
runs solved within the 1 s limit, per planner, for each
world family of config/bench/worlds/voxel_scaling (density10/20/30: 10 m forests with that
many trunks; len20/len40: 20 m and 40 m forests with 20 trunks per 10 m).

  tools/voxel_scaling.py results.csv > table.md
"""
import csv
import statistics
import sys

FAMILIES = [("density10", "10 m, 10 trunks"), ("density20", "10 m, 20 trunks"),
            ("density30", "10 m, 30 trunks"), ("len20", "20 m, 40 trunks"), ("len40", "40 m, 80 trunks")]


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    planners = list(dict.fromkeys(r["planner"] for r in rows))
    print("| family | " + " | ".join("{} ms (success)".format(p) for p in planners) + " |")
    print("|---|" + "---:|" * len(planners))
    for family, label in FAMILIES:
        cells = []
        for p in planners:
            rs = [r for r in rows if r["planner"] == p and r["problem"].startswith(family + "_")]
            if not rs:
                cells.append("—")
                continue
            solved = [r for r in rs if r["solved"] == "1"]
            ok = len(solved) / len(rs)
            ms = 1000 * statistics.median(float(r["time_s"]) for r in solved) if solved else float("nan")
            cells.append("{:.3f} ({:.0f} %)".format(ms, 100 * ok))
        print("| {} | {} |".format(label, " | ".join(cells)))


if __name__ == "__main__":
    main()
