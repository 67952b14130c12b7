#!/usr/bin/env bash
# Regenerates config/bench/worlds/voxel/: 20 seeded 10 x 10 x 5 m forests rasterised into 0.1 m
# OctoMaps (.bt) with a 1.0 x 1.0 x 0.8 m box robot (forest_box_NN.yaml + .bt), and beside each
# a twin problem that checks the same voxels with FCL (fcl/forest_box_NN.yaml, voxel_collision:
# fcl; same name, so the tables line up), the baseline of docs/bench/voxel. Usage: tools/voxel_worlds.sh [build/bin/mavplan]
set -euo pipefail
cd "$(dirname "$0")/.."
mavplan=${1:-build/bin/mavplan}
out=config/bench/worlds/voxel
mkdir -p "$out/fcl"
for seed in $(seq 0 19); do
  name=$(printf 'forest_box_%02d' "$seed")
  # 20 trunks at least 1.3 m apart: every gap between trunks admits the 1 m box.
  (cd "$out" && "../../../../$mavplan" generate forest --seed "$seed" --count 20 --min-gap 1.3 \
     --format bt --robot-box 1.0 1.0 0.8 --out "$name.yaml")
  sed -e "s|^  octomap: \(.*\)|  voxel_collision: fcl\n  octomap: ../\1|" \
      -e "1s|^|# FCL twin of ../$name.yaml: the same voxels, checked by FCL (tools/voxel_worlds.sh).\n|" \
      "$out/$name.yaml" > "$out/fcl/$name.yaml"
done
echo "wrote $(ls "$out"/*.bt | wc -l) OctoMaps to $out"
