#!/usr/bin/env bash
# The ROS 1 demo (docs/ros.md): a roscore of its own, the simulator as a ROS node and
# `mavplan fly config/missions/forest_moving_ros.yaml` across it; everything is stopped at the
# end, also on Ctrl-C or a failure. Usage: tools/ros_demo.sh [SEED] [OUT]
#   PORT=11411 another master port; RECORD=1 also records the flight with rosbag (OUT/flight.bag);
#   SPEED=2 runs the simulator at twice real time on /clock (use_sim_time).
set -euo pipefail
cd "$(dirname "$0")/.."
seed=${1:-0}
out=${2:-runs/ros_demo-$(date +%Y%m%d-%H%M%S)}
port=${PORT:-11411}
mkdir -p "$out"
out=$(realpath "$out")
[ -x build/bin/mavplan_ros ] || { echo "ros_demo: build/bin/mavplan_ros missing: run tools/build.sh first" >&2; exit 2; }
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_HOSTNAME=127.0.0.1 ROS_LOG_DIR=$out/ros_log
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT -- "-$p" 2>/dev/null || true; done
  sleep 2
  for p in "${pids[@]}"; do kill -KILL -- "-$p" 2>/dev/null || true; done
}
trap cleanup EXIT
# ROS's Python tools need Debian's /usr/bin/python3 (another python3 may come first on PATH).
setsid /usr/bin/python3 /usr/bin/roscore -p "$port" >"$out/roscore.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do /usr/bin/python3 /usr/bin/rostopic list >/dev/null 2>&1 && break; sleep 0.3; done
# The command stream as a vehicle-side node receives it, in a process of its own (docs/ros.md,
# "Measurements"): OUT/command_probe.json.
setsid build/bin/mavplan_ros command-probe --out "$out" >"$out/command_probe.log" 2>&1 &
pids+=($!)
speed=${SPEED:-1}
# Sim time is the master's parameter, read by each node as it starts: set before any starts.
if [ "$speed" != 1 ]; then /usr/bin/python3 /usr/bin/rosparam set /use_sim_time true; fi
setsid build/bin/mavplan_ros sim-node config/sim_worlds/forest_moving.yaml --seed "$seed" --speed "$speed" \
  --out "$out" >"$out/sim_node.log" 2>&1 &
pids+=($!)
if [ "${RECORD:-0}" = 1 ]; then
  setsid /usr/bin/python3 /usr/bin/rosbag record -O "$out/flight.bag" /mavplan/points /mavplan/odom \
    /mavplan/cmd_vel /tf >"$out/rosbag.log" 2>&1 &
  pids+=($!)
fi
set +e
build/bin/mavplan fly config/missions/forest_moving_ros.yaml --out "$out/fly"
rc=$?
set -e
cleanup
trap - EXIT
echo "ros_demo: mavplan fly exited $rc; ground truth: $(cat "$out/sim_summary.json" 2>/dev/null | tr -d '\n ' | head -c 200)"
exit $rc
