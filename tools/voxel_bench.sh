#!/usr/bin/env bash
# docs/bench/voxel: ROUNDS rounds of (mavplan with the grid collider, mavplan with FCL on the
# same voxels, the textbook OMPL setup warm in one process and with a fresh process per run)
# on the 20 voxel forests, one after another, then the table. Usage: tools/voxel_bench.sh [ROUNDS (3)] [RUNS per problem and planner (10)]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3}
runs=${2:-10}
out=docs/bench/voxel
for r in $(seq 1 "$rounds"); do
  dir=$out/round_$r
  rm -rf "$dir"
  mkdir -p "$dir"
  echo "== round $r/$rounds: grid"
  build/bin/mavplan bench config/bench/voxel.yaml --out "$dir/grid" --runs "$runs" --jobs 1 --seed "$r"
  echo "== round $r/$rounds: FCL"
  build/bin/mavplan bench config/bench/voxel_fcl.yaml --out "$dir/fcl" --runs "$runs" --jobs 1 --seed "$r"
  echo "== round $r/$rounds: textbook"
  build/bin/mavplan_textbook_ompl --runs "$runs" --seed "$r" --out "$dir/textbook.csv" \
    config/bench/worlds/voxel/forest_box_*.yaml
  echo "== round $r/$rounds: textbook, a fresh process per run"
  build/bin/mavplan_textbook_ompl --process-per-run --runs "$runs" --seed "$r" --out "$dir/textbook_process.csv" \
    config/bench/worlds/voxel/forest_box_*.yaml
done
/usr/bin/python3 tools/voxel_compare.py $(ls -d $out/round_* | sort) > $out/table.md
cat $out/table.md
