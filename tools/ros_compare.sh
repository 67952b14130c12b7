#!/usr/bin/env bash
# In process vs over ROS (docs/ros.md, issue 14): forest_moving on the same seeds, once with the
# in-process SimDrone at real time and once across a roscore (tools/ros_demo.sh), then one
# table of replan latency, cloud-to-map latency, command rate and jitter (in process; over ROS as
# the sim node receives it and as the separate command probe does), and CPU per process.
# Usage: tools/ros_compare.sh [OUT] [SEED...]   (default runs/ros_compare-<time>, seeds 1-5)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-runs/ros_compare-$(date +%Y%m%d-%H%M%S)}
shift || true
seeds=("$@")
[ ${#seeds[@]} -eq 0 ] && seeds=(1 2 3 4 5)
mkdir -p "$out"
for s in "${seeds[@]}"; do
  echo "== seed $s: in process"
  build/bin/mavplan fly config/missions/forest_moving.yaml --seed "$s" --speed 1 --quiet --out "$out/inproc_$s" \
    >"$out/inproc_$s.log" 2>&1 || true
  echo "== seed $s: over ROS"
  PORT=$((11500 + s)) tools/ros_demo.sh "$s" "$out/ros_$s" >"$out/ros_$s.log" 2>&1 || true
done
/usr/bin/python3 - "$out" "${seeds[@]}" <<'PY'
import json, sys, csv, statistics, os
out, seeds = sys.argv[1], sys.argv[2:]
def load(p):
    try: return json.load(open(p))
    except Exception: return None
def jitter_inproc(d):
    # commands.csv t_s is the drone clock (real time at --speed 1): intervals' deviation from 1/15 s
    t = [float(r['t_s']) for r in csv.DictReader(open(os.path.join(d, 'commands.csv')))]
    dev = sorted(abs(b - a - 1/15) * 1e3 for a, b in zip(t, t[1:]))
    return (len(t) - 1) / (t[-1] - t[0]), dev[int(len(dev) * 0.99)]
rows = []
for s in seeds:
    a, b = load(f'{out}/inproc_{s}/summary.json'), load(f'{out}/ros_{s}/fly/summary.json')
    truth = load(f'{out}/ros_{s}/sim_summary.json')
    probe = load(f'{out}/ros_{s}/command_probe.json') or {}
    if not a or not b or not truth:
        rows.append(f'| {s} | missing output | | | | | | | | |'); continue
    rate_a, jit_a = jitter_inproc(f'{out}/inproc_{s}')
    rows.append('| {} | {} / {} | {} / {} | {:.2f} / {:.2f} | {:.2f} / {:.2f} | {:.1f} / {:.1f} | {:.2f} / {:.2f} | {:.2f} / {:.2f} / {:.2f} | {:.1f} / {:.1f} + {:.1f} |'.format(
        s, 'goal' if a['reached_goal'] else 'NO', 'goal' if b['reached_goal'] else 'NO',
        a['collisions'], truth['collisions'],
        a['replan_latency_ms']['p50'], b['replan_latency_ms']['p50'],
        a['replan_latency_ms']['p99'], b['replan_latency_ms']['p99'],
        a['cloud_to_map_ms']['p50'], b['cloud_to_map_ms']['p50'],
        rate_a, truth.get('command_rate_hz', float('nan')),
        jit_a, truth.get('command_interval_deviation_ms', {}).get('p99', float('nan')),
        probe.get('command_interval_deviation_ms', {}).get('p99', float('nan')),
        a['process_cpu_s'], b['process_cpu_s'], truth.get('cpu_s', float('nan'))))
table = ['| seed | goal (in / ROS) | collisions | replan p50 ms | replan p99 ms | cloud→map p50 ms | command Hz | interval deviation p99 ms (in process / sim node / probe) | CPU s (in / ROS fly + sim node) |',
         '|---|---|---|---:|---:|---:|---:|---:|---:|'] + rows
open(f'{out}/compare.md', 'w').write('\n'.join(table) + '\n')
print('\n'.join(table))
PY
