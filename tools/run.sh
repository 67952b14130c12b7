#!/usr/bin/env bash
# Quick start, the main job: installs what is missing, builds (Release) and flies the
# moving-obstacle forest mission in the built-in simulator. Extra arguments go to `mavplan fly`
# (e.g. --seed 3 --speed 2 --planner rrtconnect --map mavplan::OctoMapMap).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/deps.sh
bash tools/build.sh release mavplan_runtime  # the CLI and plugins only; tools/test.sh builds the rest
# Seed 1 unless the caller gives one (the CLI takes --seed once).
seed=(--seed 1)
for a in "$@"; do [[ $a == --seed || $a == --seed=* ]] && seed=(); done
./build/bin/mavplan fly config/missions/forest_moving.yaml "${seed[@]}" "$@"
