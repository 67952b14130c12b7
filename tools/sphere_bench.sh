#!/usr/bin/env bash
# docs/bench/voxel/sphere: issue 17's sphere half. ROUNDS rounds, per family (table1, forest), of
# mavplan with the grid collider on the rasterised twins (config/bench/FAMILY_grid.yaml), mavplan
# with FCL on the primitives (FAMILY_fcl.yaml), and the textbook OMPL setup on the twins' voxels
# (warm in one process, and a fresh process per run), one after another; then each family's
# table (tools/voxel_compare.py: its "FCL" columns are FCL on the primitives here).
# Usage: tools/sphere_bench.sh [ROUNDS (3)] [RUNS per problem and planner (10)]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3}
runs=${2:-10}
[ -d config/bench/worlds/sphere_grid ] || tools/sphere_grid_worlds.sh
for family in table1 forest; do
  [ "$family" = table1 ] && worlds=config/bench/worlds/sphere_grid/table1_boxes_*.yaml ||
    worlds=config/bench/worlds/sphere_grid/forest_*.yaml
  out=docs/bench/voxel/sphere/$family
  for r in $(seq 1 "$rounds"); do
    dir=$out/round_$r
    rm -rf "$dir"
    mkdir -p "$dir"
    echo "== $family, round $r/$rounds: grid"
    build/bin/mavplan bench "config/bench/${family}_grid.yaml" --out "$dir/grid" --runs "$runs" --jobs 1 --seed "$r"
    echo "== $family, round $r/$rounds: FCL on the primitives"
    build/bin/mavplan bench "config/bench/${family}_fcl.yaml" --out "$dir/fcl" --runs "$runs" --jobs 1 --seed "$r"
    echo "== $family, round $r/$rounds: textbook"
    # shellcheck disable=SC2086 # the glob is meant to expand
    build/bin/mavplan_textbook_ompl --runs "$runs" --seed "$r" --out "$dir/textbook.csv" $worlds
    echo "== $family, round $r/$rounds: textbook, a fresh process per run"
    # shellcheck disable=SC2086
    build/bin/mavplan_textbook_ompl --process-per-run --runs "$runs" --seed "$r" --out "$dir/textbook_process.csv" $worlds
    rm -f "$dir"/*/runs.jsonl  # large; summary.md and results.csv keep every figure
  done
  /usr/bin/python3 tools/voxel_compare.py $(ls -d "$out"/round_* | sort) > "$out/table.md"
  echo "== $family"
  cat "$out/table.md"
done
