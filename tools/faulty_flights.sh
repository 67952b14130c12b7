#!/usr/bin/env bash
# The faulty-config flights of issue 16, rerun: forest_moving with a config that used to fly
# unsafely (speed 10 m/s, a 0.1 m or 0.1 Hz lidar) or a primary planner that misbehaves every
# time (tests/plugins/misbehaving_planners.cpp; needs the test plugins of a full build), with
# the RRT-Connect fallback. Prints one line per flight: outcome, collisions, min clearance.
# Usage: tools/faulty_flights.sh [SPEED] [SEED...]   (default speed 4, seeds 1 2 3)
set -uo pipefail
cd "$(dirname "$0")/.."
speed=${1:-4}
shift || true
seeds=("$@")
[ ${#seeds[@]} -eq 0 ] && seeds=(1 2 3)
bin=${MAVPLAN:-build/bin/mavplan}
dir=${OUT:-runs/faulty-$(date +%Y%m%d-%H%M%S)}
mkdir -p "$dir"
base=$PWD/config/missions/forest_moving.yaml
registry="$dir/planners.yaml"
{
  echo "plugin_path: [$PWD/build/test_plugins/misbehaving]"
  sed -n '/^default_planner:/,$p' config/planners.yaml
  for t in Fail Straight NanPath Throw Hang; do echo "  bad_$t: {type: test::${t}Planner}"; done
} >"$registry"

variant() {  # variant NAME SED-EXPRESSION...: a copy of forest_moving with the edits
  local name=$1; shift
  local f="$dir/$name.yaml"
  sed -e "s|\.\./sim_worlds/|$PWD/config/sim_worlds/|; s|\.\./perception.yaml|$PWD/config/perception.yaml|" "$@" \
    "$base" >"$f"
  echo "$f"
}
fly() {  # fly NAME MISSION [ARGS...]
  local name=$1 mission=$2; shift 2
  for seed in "${seeds[@]}"; do
    local out="$dir/$name-seed$seed"
    "$bin" fly "$mission" --seed "$seed" --speed "$speed" --quiet --out "$out" "$@" >"$out.log" 2>&1
    local rc=$?
    if [ -f "$out/summary.json" ]; then
      /usr/bin/python3 - "$name" "$seed" "$rc" "$out/summary.json" <<'PY'
import json, sys
name, seed, rc, path = sys.argv[1:]
s = json.load(open(path))
print(f"{name:28} seed {seed}  exit {rc}  {s['final_state']:7} {s['collisions']} collisions  "
      f"min clearance {s['min_clearance_m']:.2f} m  {s['distance_m']:.0f} m flown  "
      f"safe speed {s.get('safe_speed_mps', 0):.2f} m/s  {s['reason']}")
PY
    else
      echo "$(printf '%-28s' "$name") seed $seed  exit $rc  refused: $(grep -m1 'error' "$out.log")"
    fi
  done
}

fly "max_speed_mps: 10" "$(variant speed10 -e 's/max_speed_mps: 1.5/max_speed_mps: 10/')"
fly "lidar_max_range_m: 0.1" "$(variant range01 -e 's/seed: 0}/seed: 0, lidar_max_range_m: 0.1, lidar_min_range_m: 0.05}/')"
fly "lidar_rate_hz: 0.1" "$(variant rate01 -e 's/seed: 0}/seed: 0, lidar_rate_hz: 0.1}/')"
for t in Fail Straight NanPath Throw Hang; do
  m=$(variant "bad_$t" -e "s|^planner: .*|planner: bad_$t\nplanners: $registry|")
  fly "primary planner: $t" "$m"
done
