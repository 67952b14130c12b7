#!/usr/bin/env python3
"""Prints the paper's Table 1 beside ours, from a `mavplan bench config/bench/table1.yaml` results.csv.

Usage: tools/repro_table1.py DIR/results.csv > table.md
Ours: per problem, the median over solved runs of the time to the first exact solution (ms) and
of path_cost, for A* (`astar`), OMPL's RRT* (`rrtstar`) and the improved RRT* (`improved_rrtstar`).
"""
import csv
import statistics
import sys

# Kulathunga et al., Table 1: time (ms) A*, RRT*, proposed; path_cost A*, RRT*, proposed.
PAPER = [
    (12.45, 180.91, 1.56, 1.46, 1.32, 0.78),
    (9.45, 149.96, 1.39, 1.23, 1.29, 0.79),
    (17.99, 558.88, 3.75, 1.58, 1.34, 0.79),
    (9.76, 103.60, 1.65, 1.78, 1.27, 1.00),
    (10.12, 557.22, 1.27, 1.34, 1.35, 0.82),
    (10.13, 161.70, 1.74, 1.260, 1.27, 0.81),
    (9.68, 548.10, 1.26, 1.89, 1.31, 0.78),
    (10.49, 98.14, 1.37, 1.45, 1.28, 0.80),
    (9.84, 2300.89, 1.60, 1.28, 1.28, 0.79),
    (9.47, 111.61, 1.63, 1.89, 1.31, 0.79),
]
PLANNERS = ["astar", "rrtstar", "improved_rrtstar"]


def main(path):
    rows = list(csv.DictReader(open(path, newline="")))
    problems = sorted({r["problem"] for r in rows})
    if len(problems) != len(PAPER):
        sys.exit(f"{path}: expected {len(PAPER)} problems (the table1 bench), found {len(problems)}")
    cell = {}
    for r in rows:
        if r["planner"] in PLANNERS and r["solved"] == "1":
            cell.setdefault((r["problem"], r["planner"]), []).append(r)
    print("| No. | paper A* ms | paper RRT* ms | paper Ppsd ms | ours A* ms | ours RRT* ms | ours improved ms "
          "| paper cost A* / RRT* / Ppsd | ours cost A* / RRT* / improved |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    ratios_paper, ratios_ours = [], []
    for i, problem in enumerate(problems):
        times, costs = [], []
        for planner in PLANNERS:
            runs = cell.get((problem, planner), [])
            times.append(statistics.median(float(r["time_s"]) * 1e3 for r in runs) if runs else float("nan"))
            costs.append(statistics.median(float(r["path_cost"]) for r in runs) if runs else float("nan"))
        p = PAPER[i]
        ratios_paper.append(p[1] / p[2])
        ratios_ours.append(times[1] / times[2])
        print(f"| {i + 1} | {p[0]:.2f} | {p[1]:.2f} | {p[2]:.2f} | {times[0]:.2f} | {times[1]:.3f} | {times[2]:.3f} "
              f"| {p[3]:.2f} / {p[4]:.2f} / {p[5]:.2f} | {costs[0]:.3f} / {costs[1]:.3f} / {costs[2]:.3f} |")
    print()
    print(f"RRT* time / improved time, median over the ten worlds: paper {statistics.median(ratios_paper):.0f}x, "
          f"ours {statistics.median(ratios_ours):.2f}x.")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
