#!/usr/bin/env python3
"""The table of docs/bench/voxel: mavplan with the voxel grid collider, mavplan with FCL on the
same voxels, and the textbook OMPL setup, on the same problems, over several rounds.

  tools/voxel_compare.py ROUND_DIR [ROUND_DIR ...] > table.md

Each ROUND_DIR holds grid/results.csv and, when present, fcl/results.csv (`mavplan bench`), textbook.csv
(`mavplan_textbook_ompl`, warm in one process) and, when present, textbook_process.csv (the
same with --process-per-run, a fresh process per run as `mavplan bench` does), run one after
another in the same hour. Per round: times are medians
over every run (an unsolved run counts at the time it gave up, as in the bench's summaries);
success is the share of runs with an exact solution; length / A* is each run's smoothed length
over the median A* smoothed length of its problem (raw length for the textbook). The table
gives the median over rounds of each figure, and the ratios of every round."""
import csv
import os
import statistics
import sys

ORDER = ["improved_rrtstar", "improved_rrtconnect", "rrtconnect", "rrtstar", "bitstar", "astar"]
IMPROVED = ["improved_rrtstar", "improved_rrtconnect"]


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def summary(results, length_key):
    astar = {}
    for r in results:
        if r["planner"] == "astar" and r["solved"] == "1":
            astar.setdefault(r["problem"], []).append(float(r[length_key]))
    astar = {p: statistics.median(v) for p, v in astar.items()}
    by_planner = {}
    for r in results:
        by_planner.setdefault(r["planner"], []).append(r)
    table = {}
    for planner, rs in by_planner.items():
        solved = [r for r in rs if r["solved"] == "1"]
        ratios = [float(r[length_key]) / astar[r["problem"]] for r in solved if r["problem"] in astar]
        table[planner] = {
            "runs": len(rs),
            "ms": 1000 * statistics.median(float(r["time_s"]) for r in rs),
            "success": len(solved) / len(rs),
            "length": statistics.median(ratios) if ratios else float("nan"),
        }
    return table


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    rounds = []
    for d in sys.argv[1:]:
        rounds.append({
            "grid": summary(rows(d + "/grid/results.csv"), "smoothed_length_m"),
            "fcl": (summary(rows(d + "/fcl/results.csv"), "smoothed_length_m")
                    if os.path.exists(d + "/fcl/results.csv") else {}),
            "book": summary(rows(d + "/textbook.csv"), "length_m"),
            "fresh": (summary(rows(d + "/textbook_process.csv"), "length_m")
                      if os.path.exists(d + "/textbook_process.csv") else {}),
        })
    med = statistics.median
    print("| planner | grid median (ms) | FCL median (ms) | textbook median (ms): warm / fresh process "
          "| grid / textbook warm (per round) | grid / textbook fresh process (per round) "
          "| FCL / grid (per round) | success grid / FCL / textbook | smoothed length / A\\* (grid) "
          "| runs per round |")
    print("|---|---:|---:|---:|---|---|---|---|---:|---:|")
    for p in ORDER:
        if p not in rounds[0]["grid"]:
            continue
        g = [r["grid"][p] for r in rounds]
        f = [r["fcl"][p] for r in rounds if p in r["fcl"]]
        t = [r["book"][p] for r in rounds if p in r["book"]]
        gt = [r["grid"][p]["ms"] / r["book"][p]["ms"] for r in rounds if p in r["book"]]
        fg = [r["fcl"][p]["ms"] / r["grid"][p]["ms"] for r in rounds if p in r["fcl"]]
        fresh = [r["fresh"][p] for r in rounds if p in r["fresh"]]
        gf = [r["grid"][p]["ms"] / r["fresh"][p]["ms"] for r in rounds if p in r["fresh"]]
        fmt = lambda xs: ("**{:.2f}×** ({})".format(med(xs), ", ".join("{:.2f}".format(x) for x in xs))
                          if xs else "—")
        success = "{:.1f} / {} / {}".format(
            100 * med(x["success"] for x in g),
            "{:.1f}".format(100 * med(x["success"] for x in f)) if f else "—",
            "{:.1f} %".format(100 * med(x["success"] for x in t)) if t else "— %")
        book = "{} / {}".format("{:.3f}".format(med(x["ms"] for x in t)) if t else "—",
                                "{:.3f}".format(med(x["ms"] for x in fresh)) if fresh else "—")
        print("| {} | {:.3f} | {} | {} | {} | {} | {} | {} | {:.3f} | {} |".format(
            p, med(x["ms"] for x in g),
            "{:.3f}".format(med(x["ms"] for x in f)) if f else "—",
            book, fmt(gt), fmt(gf), fmt(fg), success, med(x["length"] for x in g), g[0]["runs"]))

    # The improved planners' targets (issue 17), on the grid: time to first solution against
    # RRT-Connect's in the same round, success within the 1 s limit, smoothed length / A*.
    print()
    print("| improved planner | median time / RRT-Connect's (per round) | success ≤ 1 s | smoothed length / A\\* |")
    print("|---|---|---:|---:|")
    for p in IMPROVED:
        if p not in rounds[0]["grid"] or "rrtconnect" not in rounds[0]["grid"]:
            continue
        ratio = [r["grid"][p]["ms"] / r["grid"]["rrtconnect"]["ms"] for r in rounds]
        print("| {} | **{:.2f}×** ({}) | {:.1f} % | {:.3f} |".format(
            p, med(ratio), ", ".join("{:.2f}".format(x) for x in ratio),
            100 * med(r["grid"][p]["success"] for r in rounds),
            med(r["grid"][p]["length"] for r in rounds)))


if __name__ == "__main__":
    main()
