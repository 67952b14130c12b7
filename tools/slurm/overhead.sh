#!/usr/bin/env bash
# The scheduler's overhead (docs/cluster.md): config/bench/cluster_overhead.yaml (200 planning
# runs) with `--jobs 2` in this shell vs `--slurm 2` (2 tasks of 1 core) on the local cluster,
# from the command to the merged results.csv; REPEATS times each, alternating; a table of the
# wall times and their medians. Needs root (the local cluster). Usage: tools/slurm/overhead.sh [REPEATS] [OUT]
set -euo pipefail
cd "$(dirname "$0")/../.."
repeats=${1:-3}
out=${2:-runs/slurm_overhead-$(date +%Y%m%d-%H%M%S)}
mkdir -p "$out"
out=$(realpath "$out")
bench=config/bench/cluster_overhead.yaml
state=$out/cluster
trap 'tools/slurm/local_cluster.sh down "$state" >/dev/null 2>&1 || true' EXIT
eval "$(tools/slurm/local_cluster.sh up "$state")"
now() { date +%s.%N; }
rows=()
for r in $(seq "$repeats"); do
  t0=$(now)
  build/bin/mavplan bench "$bench" --jobs 2 --out "$out/local_$r" >"$out/local_$r.log" 2>&1
  t1=$(now)
  build/bin/mavplan bench "$bench" --slurm 2 --out "$out/slurm_$r" >"$out/slurm_$r.log" 2>&1
  ids=$(sed -n 's/^submitted job array \([0-9]*\) .* merge job \([0-9]*\) .*/\1,\2/p' "$out/slurm_$r.log")
  while [ -n "$(squeue -h -j "$ids" -o %i 2>/dev/null)" ]; do sleep 0.2; done
  t2=$(now)
  grep -q "merged 200 of 200 runs" "$out/slurm_$r/slurm/merge.log" || { echo "overhead: run $r did not merge all 200 runs" >&2; exit 1; }
  rows+=("$(echo "$t0 $t1 $t2" | awk -v r="$r" '{printf "%d %.1f %.1f", r, $2 - $1, $3 - $2}')")
  echo "repeat $r: --jobs 2 $(echo "${rows[-1]}" | cut -d' ' -f2) s, --slurm 2 $(echo "${rows[-1]}" | cut -d' ' -f3) s"
done
printf '%s\n' "${rows[@]}" | /usr/bin/python3 -c '
import sys, statistics
rows = [l.split() for l in sys.stdin if l.strip()]
print("| repeat | --jobs 2 (s) | --slurm 2 (s) | slurm / local |")
print("|---:|---:|---:|---:|")
for r, a, b in rows: print(f"| {r} | {float(a):.1f} | {float(b):.1f} | {float(b)/float(a):.3f} |")
a = statistics.median(float(r[1]) for r in rows); b = statistics.median(float(r[2]) for r in rows)
print(f"| median | {a:.1f} | {b:.1f} | {b/a:.3f} (+{b-a:.1f} s) |")
' | tee "$out/overhead.md"
