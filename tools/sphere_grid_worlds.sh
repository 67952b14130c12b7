#!/usr/bin/env bash
# Regenerates config/bench/worlds/sphere_grid/: the ten Table 1 box worlds and the ten forests of
# config/bench/worlds/ (the same seeds, hence the same primitives) rasterised into 0.1 m OctoMaps
# (.bt) beside a problem file each, the robot the same 0.3 m sphere. mavplan checks these voxels
# with its grid collider; the primitives themselves go through FCL (config/bench/table1.yaml,
# forest.yaml). docs/bench/voxel/sphere/ compares both with the textbook OMPL setup on the voxels.
# Usage: tools/sphere_grid_worlds.sh [build/bin/mavplan]
set -euo pipefail
cd "$(dirname "$0")/.."
mavplan=$(realpath "${1:-build/bin/mavplan}")
out=config/bench/worlds/sphere_grid
mkdir -p "$out"
for seed in $(seq 0 9); do
  for kind in boxes forest; do
    [ "$kind" = boxes ] && name=$(printf 'table1_boxes_%02d' "$seed") || name=$(printf 'forest_%02d' "$seed")
    # Same primitives as ../$name.yaml (the generators are pure functions of seed and options).
    (cd "$out" && "$mavplan" generate "$kind" --seed "$seed" --format bt --out "$name.yaml")
  done
done
echo "wrote $(ls "$out"/*.bt | wc -l) OctoMaps to $out"
