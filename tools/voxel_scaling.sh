#!/usr/bin/env bash
# How planning time grows with world size and obstacle density (docs/bench/voxel/scaling):
# regenerates config/bench/worlds/voxel_scaling/ (5 seeds each of: 10 m forests with 10, 20 and
# 30 trunks, and 20 m and 40 m forests at the 10 m density of 20 trunks), 0.1 m OctoMaps with the
# 1.0 x 1.0 x 0.8 m box robot, then runs config/bench/voxel_scaling.yaml over them.
# Usage: tools/voxel_scaling.sh [RUNS per problem and planner (5)]
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
mavplan=$PWD/build/bin/mavplan
out=config/bench/worlds/voxel_scaling
mkdir -p "$out"
rm -f "$out"/*.yaml "$out"/*.bt
make_world() {  # NAME LENGTH COUNT SEED
  # 1.3 m between trunk surfaces in the length sweep, as in the 20 forests of docs/bench/voxel;
  # 1.0 m in the density sweep, so that 30 trunks fit (the 1 m box then passes some gaps only
  # exactly aligned, or not at all: denser is harder, as it should be).
  local gap=1.3
  if [ "$1" != "${1#density}" ]; then gap=1.0; fi
  (cd "$out" && "$mavplan" generate forest --seed "$4" --length "$2" --count "$3" --min-gap "$gap" \
     --format bt --robot-box 1.0 1.0 0.8 --out "$1_s$4.yaml" >/dev/null)
}
for seed in 0 1 2 3 4; do
  for count in 10 20 30; do make_world "density${count}" 10 "$count" "$seed"; done
  make_world len20 20 40 "$seed"
  make_world len40 40 80 "$seed"
done
echo "wrote $(ls "$out"/*.bt | wc -l) OctoMaps to $out"
rm -rf docs/bench/voxel/scaling
build/bin/mavplan bench config/bench/voxel_scaling.yaml --out docs/bench/voxel/scaling --runs "$runs" --jobs 1
/usr/bin/python3 tools/voxel_scaling.py docs/bench/voxel/scaling/results.csv > docs/bench/voxel/scaling/table.md
cat docs/bench/voxel/scaling/table.md
