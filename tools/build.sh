#!/usr/bin/env bash
# Configures and builds mavplan. Usage: tools/build.sh [release|asan|tsan] [TARGET...]
# (default release, every target; tools/run.sh builds only mavplan_runtime: the CLI and plugins).
# Build trees: build/ (release), build-asan/, build-tsan/.
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}
shift || true
targets=()
for t in "$@"; do targets+=(--target "$t"); done
case "$preset" in
  release) dir=build; flags=(-DCMAKE_BUILD_TYPE=Release) ;;
  asan) dir=build-asan; flags=(-DCMAKE_BUILD_TYPE=Debug -DMAVPLAN_SANITIZE=address) ;;
  tsan) dir=build-tsan; flags=(-DCMAKE_BUILD_TYPE=Debug -DMAVPLAN_SANITIZE=thread) ;;
  *) echo "usage: $0 [release|asan|tsan]" >&2; exit 2 ;;
esac
# ccache: paths inside the checkout hashed relative to it, so a fresh clone elsewhere (CI)
# reuses the objects this machine already compiled.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f "$dir/CMakeCache.txt" ]; then
  cmake -S . -B "$dir" "${generator[@]}" "${flags[@]}"
fi
start=$(date +%s)
cmake --build "$dir" -j "$(nproc)" "${targets[@]}"
echo "build ($preset${1:+, $*}): $(( $(date +%s) - start )) s in $dir/"
