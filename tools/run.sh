#!/usr/bin/env bash
# Quick start, the main job: installs what is missing, builds (Release) and runs a planning
# query with the paper's improved RRT* and four others on the example forest. (The simulated mission replaces this
# once `mavplan fly` lands: see README "Status".)
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/deps.sh
bash tools/build.sh release
problem=${1:-config/problems/forest.yaml}
for planner in improved_rrtstar rrtstar bitstar rrtconnect astar; do
  echo
  ./build/bin/mavplan plan "$problem" --planner "$planner" --time-limit 2 --seed 1
done
