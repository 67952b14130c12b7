#!/usr/bin/env python3
"""The real-time campaign's shards in one table (issue 15): per family, over every shard filed
under docs/campaign/shard_NN/COMMIT/ by a `mavplan bench config/bench/campaign.yaml --shard
N/20` run: flights, at the goal, collisions, min clearance, the longest hold, replans (median),
flights with replan p99 < 20 ms, the worst flight's p99; then every flight that misses a
target, with its shard, commit, picture and why (from each shard's own table).

  tools/campaign_merge.py > docs/campaign/real_time.md
  tools/campaign_merge.py --svg docs/campaign/real_time.svg > docs/campaign/real_time.md   # and a picture

Shards flown at different commits are merged as they are: the table says which commits.
Prediction errors and phantom tracks are left to the lock-step table (one commit, the same
flights whatever the machine's load).
"""
import csv
import glob
import os
import re
import statistics
import sys

ROOT = "docs/campaign"
LATENCY_TARGET_MS = 20.0


def shard_dirs():
    out = []
    for d in sorted(glob.glob(os.path.join(ROOT, "shard_*", "*", "results_motion_on.csv"))):
        d = os.path.dirname(d)
        if not os.path.exists(os.path.join(d, "table_motion_on.md")):
            sys.exit("campaign_merge: %s has results_motion_on.csv but no table_motion_on.md "
                     "(tools/campaign_table.py writes it)" % d)
        shard = int(re.search(r"shard_(\d+)", d).group(1))
        out.append((shard, os.path.basename(d), d))
    shards = [s for s, _, _ in out]
    twice = sorted({s for s in shards if shards.count(s) > 1})
    if twice:
        sys.exit("campaign_merge: shard(s) %s filed under more than one commit: keep one" % twice)
    return out


def family_holds(table_md):
    """family -> the longest hold (s) from a shard's per-family table."""
    holds = {}
    with open(table_md) as f:
        lines = f.read().splitlines()
    header = next(l for l in lines if l.startswith("| family | flights"))
    col = [c.strip() for c in header.strip("|").split("|")].index("longest hold (s)")
    for l in lines:
        cells = [c.strip() for c in l.strip("|").split("|")]
        if len(cells) > col and l.startswith("| ") and not l.startswith("| family") and cells[1].isdigit():
            holds[cells[0]] = float(cells[col])
    return holds


def misses(table_md, shard_dir):
    """(family, seed, link, what) for every flight the shard's table lists as missing a target."""
    out, inside = [], False
    with open(table_md) as f:
        for l in f.read().splitlines():
            if l.startswith("| family | seed"):
                inside = True
                continue
            if not inside or not l.startswith("| ") or l.startswith("|---"):
                continue
            family, seed, flight, what = [c.strip() for c in l.strip("|").split("|")][:4]
            link = ""
            # A link to flights/on_N.svg, or (older tables) the run's own runs/N/flight.svg.
            m = re.search(r"flights/on_(\d+)\.svg", flight) or re.search(r"runs/(\d+)/flight\.svg", flight)
            svg = os.path.join(shard_dir, "flights", "on_%s.svg" % m.group(1)) if m else ""
            if svg and os.path.exists(svg):
                link = os.path.relpath(svg, ROOT)
            out.append((family, int(seed), link, what))
    return out


def write_svg(path, fam):
    """Per family, a bar of its flights: green with replan p99 < 20 ms, amber without; a red
    mark per flight with a collision; the longest hold at the end of the bar."""
    row, left, scale = 22, 120, 6.0
    width = left + scale * max(e["flights"] for e in fam.values()) + 190
    height = row * (len(fam) + 2) + 10
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" '
           'font-size="12">' % (width, height),
           '<rect width="100%" height="100%" fill="white"/>',
           '<text x="8" y="16" font-weight="bold">Real-time campaign: flights per family</text>',
           '<text x="8" y="%d" fill="#2a8a3e">green: replan p99 &lt; 20 ms</text>' % (height - 8),
           '<text x="190" y="%d" fill="#d98c00">amber: p99 over 20 ms</text>' % (height - 8),
           '<text x="360" y="%d" fill="#c62828">red: a collision</text>' % (height - 8)]
    for i, family in enumerate(sorted(fam)):
        e = fam[family]
        y = row * (i + 1) + 6
        fast_w, slow_w = scale * e["fast"], scale * (e["flights"] - e["fast"])
        out.append('<text x="%d" y="%d" text-anchor="end">%s</text>' % (left - 6, y + 13, family))
        out.append('<rect x="%d" y="%d" width="%.1f" height="16" fill="#2a8a3e"/>' % (left, y, fast_w))
        out.append('<rect x="%.1f" y="%d" width="%.1f" height="16" fill="#d98c00"/>' % (left + fast_w, y, slow_w))
        for k in range(e["coll"]):
            out.append('<rect x="%.1f" y="%d" width="4" height="16" fill="#c62828"/>' % (left + 2 + 6 * k, y))
        out.append('<text x="%.1f" y="%d">%d/%d, hold %.2f s</text>' % (
            left + fast_w + slow_w + 6, y + 13, e["fast"], e["flights"], e["hold"]))
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    svg = sys.argv[sys.argv.index("--svg") + 1] if "--svg" in sys.argv else None
    shards = shard_dirs()
    if not shards:
        sys.exit("campaign_merge: no shard under %s/shard_NN/COMMIT/" % ROOT)
    fam = {}
    listed = []
    for shard, commit, d in shards:
        holds = family_holds(os.path.join(d, "table_motion_on.md"))
        with open(os.path.join(d, "results_motion_on.csv"), newline="") as f:
            for r in csv.DictReader(f):
                e = fam.setdefault(r["mission"], {"flights": 0, "goal": 0, "coll": 0, "clear": [], "replans": [],
                                                  "fast": 0, "p99": [], "hold": 0.0})
                e["flights"] += 1
                e["goal"] += int(r["reached_goal"])
                e["coll"] += int(r["collisions"]) > 0
                e["clear"].append(float(r["min_clearance_m"]))
                e["replans"].append(int(r["replans"]))
                p99 = float(r["replan_latency_p99_ms"]) if r["replan_latency_p99_ms"] else 0.0
                e["p99"].append(p99)
                e["fast"] += p99 < LATENCY_TARGET_MS
        for family, hold in holds.items():
            if family in fam:
                fam[family]["hold"] = max(fam[family]["hold"], hold)
        for family, seed, link, what in misses(os.path.join(d, "table_motion_on.md"), d):
            listed.append((family, seed, shard, commit, link, what))

    if not fam:
        sys.exit("campaign_merge: the shards' results_motion_on.csv files hold no flight")
    commits = sorted({c for _, c, _ in shards}, key=lambda c: min(s for s, cc, _ in shards if cc == c))
    n = sum(e["flights"] for e in fam.values())
    print("# The real-time campaign, shard by shard merged (issue 15)\n")
    print("Written by `tools/campaign_merge.py > docs/campaign/real_time.md` from the shards under "
          "docs/campaign/shard_NN/COMMIT/ (%d shards, %d flights; commits %s). Each shard was flown with "
          "`build/bin/mavplan bench config/bench/campaign.yaml --shard N/20 --out runs/campaign-N --jobs 1` "
          "on an otherwise idle 2-core machine.\n" % (len(shards), n, ", ".join(commits)))
    print("| family | flights | at goal | collisions | min clearance (m) | longest hold (s) | replans (median) "
          "| flights with replan p99 < 20 ms | worst p99 (ms) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    tot = {"flights": 0, "goal": 0, "coll": 0, "fast": 0}
    for family in sorted(fam):
        e = fam[family]
        for k in tot:
            tot[k] += e[k]
        print("| %s | %d | %d | %d | %.2f | %.2f | %.0f | %d | %.0f |" % (
            family, e["flights"], e["goal"], e["coll"], min(e["clear"]), e["hold"],
            statistics.median(e["replans"]), e["fast"], max(e["p99"])))
    print("\nIn all: %d flights, %d at the goal (%.1f %%), %d with a collision, %d with replan p99 < 20 ms "
          "(%.1f %%), longest hold %.2f s.\n" % (
              tot["flights"], tot["goal"], 100.0 * tot["goal"] / tot["flights"], tot["coll"], tot["fast"],
              100.0 * tot["fast"] / tot["flights"], max(e["hold"] for e in fam.values())))
    if svg:
        write_svg(svg, fam)
        print("![flights per family](%s)\n" % os.path.relpath(svg, ROOT))
    print("## Every flight that misses a target\n")
    print("From each shard's own table (`tools/campaign_table.py`); the picture is the flight's "
          "`flight.svg` where the shard kept it.\n")
    print("| family | seed | shard | commit | flight | what |")
    print("|---|---:|---:|---|---|---|")
    for family, seed, shard, commit, link, what in sorted(listed):
        print("| %s | %d | %d | %s | %s | %s |" % (family, seed, shard, commit,
                                                 "[svg](%s)" % link if link else "-", what))


if __name__ == "__main__":
    main()
