#!/usr/bin/env bash
# The plugin SDK end to end: installs the build to a fresh prefix, builds every example out of
# tree against that prefix only, and runs them through the installed CLI.
#
#   tests/sdk/test_sdk.sh BUILD_DIR SOURCE_DIR
#
# Work files go to BUILD_DIR/sdk_test (a fixed path, so ccache hits on reruns). Every check
# prints what it expected and what it got on failure.
set -euo pipefail

build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
work=$build/sdk_test
prefix=$work/prefix
mavplan=$prefix/bin/mavplan

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
step() { echo "== $*"; }
# expect_contains TEXT PATTERN WHAT
expect_contains() { grep -qF -- "$2" <<<"$1" || fail "$3: expected '$2' in:"$'\n'"$1"; }
json_number() { grep -o "\"$2\": *[0-9.]*" <<<"$1" | head -n1 | sed 's/.*: *//'; }
# csv_rows FILE PLANNER COLUMN...: those columns of PLANNER's rows, by header name (the CSV
# gains columns as bench grows), space-separated.
csv_rows() {
  local file=$1 planner=$2
  shift 2
  awk -F, -v planner="$planner" -v want="$*" '
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; n = split(want, names, " ")
              for (k = 1; k <= n; k++) if (!(names[k] in col)) { print "no column " names[k] > "/dev/stderr"; exit 1 }
              next }
    $col["planner"] == planner { line = ""; for (k = 1; k <= n; k++) line = line (k > 1 ? " " : "") $col[names[k]]; print line }
  ' "$file"
}

# Only what this test sets: no plugin directories or registries from the caller's environment.
unset MAVPLAN_PLUGIN_PATH MAVPLAN_PLANNERS
# ccache: paths under the work directory count as relative, so a fresh clone elsewhere still hits.
export CCACHE_BASEDIR=$work
rm -rf "$work"
mkdir -p "$work/src"

generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

# configure_and_build NAME: a fresh build of $work/src/NAME in $work/src/NAME/build.
configure_and_build() {
  local dir=$work/src/$1
  cmake -S "$dir" -B "$dir/build" "${generator[@]}" "${launcher[@]}" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON >"$dir/configure.log" 2>&1 ||
    { cat "$dir/configure.log"; fail "$1: configure against $prefix"; }
  cmake --build "$dir/build" -j 2 >"$dir/build.log" 2>&1 || { cat "$dir/build.log"; fail "$1: build"; }
  local found
  found=$(sed -n 's/^mavplan_DIR:PATH=//p' "$dir/build/CMakeCache.txt")
  [ "$found" = "$prefix/lib/cmake/mavplan" ] || fail "$1: found the mavplan package in '$found', not in $prefix"
  # Nothing of the source or build tree may leak into the example's build.
  if grep -rqF -e "$src/framework" -e "$build/include" -e "$build/lib" "$dir/build/build.ninja" \
    "$dir/build/CMakeFiles" 2>/dev/null; then
    fail "$1: its build refers to the mavplan source or build tree"
  fi
}

step "install to $prefix"
cmake --install "$build" --prefix "$prefix" >"$work/install.log" 2>&1 || { cat "$work/install.log"; fail "cmake --install"; }
for f in bin/mavplan lib/libmavplan_framework.so lib/libmavplan_world_io.so include/mavplan/plugin.hpp \
  include/mavplan/version.hpp lib/cmake/mavplan/mavplanConfig.cmake lib/cmake/mavplan/MavplanPlugin.cmake \
  share/mavplan/config/planners.yaml lib/mavplan/plugins/libmavplan_ompl_planners.so \
  lib/mavplan/plugins/libmavplan_ellipsoid_sampler.so; do
  [ -e "$prefix/$f" ] || fail "not installed: $prefix/$f"
done
abi=$(sed -n 's/^#define MAVPLAN_PLUGIN_ABI_VERSION \([0-9]*\)$/\1/p' "$prefix/include/mavplan/version.hpp")
[ -n "$abi" ] || fail "no MAVPLAN_PLUGIN_ABI_VERSION in the installed version.hpp"

step "the installed CLI finds the installed plugins and registry by default"
listing=$(cd "$work" && "$mavplan" plugins)
expect_contains "$listing" "  $prefix/lib/mavplan/plugins  [default, next to libmavplan_framework]" "mavplan plugins"
[ "$(sed -n '2,/^$/p' <<<"$listing" | grep -c '\[')" = 1 ] || fail "the search path is not just the prefix's plugin directory:"$'\n'"$listing"
expect_contains "$listing" "library: $prefix/lib/mavplan/plugins/libmavplan_ellipsoid_sampler.so" "mavplan plugins"
if grep "library:" <<<"$listing" | grep -vqF "$prefix/lib/mavplan/plugins/"; then
  fail "a plugin was loaded from outside the prefix:"$'\n'"$(grep "library:" <<<"$listing" | grep -vF "$prefix/")"
fi
registry=$(cd "$work" && "$mavplan" planners)
expect_contains "$registry" "registry $prefix/share/mavplan/config/planners.yaml" "mavplan planners"

step "build the examples out of tree"
cp -r "$src/examples/gaussian_sampler" "$src/examples/custom_planner" "$work/src/"
rm -rf "$work/src/gaussian_sampler/build" "$work/src/custom_planner/build"  # a developer's own build
mkdir -p "$work/src/plan_one_query"
cp "$src/examples/CMakeLists.txt" "$src/examples/plan_one_query.cpp" "$work/src/plan_one_query/"
for example in gaussian_sampler custom_planner plan_one_query; do
  configure_and_build $example
done

step "gaussian_sampler: the library checks out and the registry loads it by config"
cd "$work/src/gaussian_sampler"
sampler_lib=$PWD/build/plugins/libexample_gaussian_sampler.so
check=$("$mavplan" plugins --check "$sampler_lib") || fail "mavplan plugins --check $sampler_lib"
expect_contains "$check" "ok: $sampler_lib" "plugins --check"
expect_contains "$check" "sampler  example::GaussianSampler: 2 parameters" "plugins --check"
listing=$("$mavplan" plugins --plugin-path build/plugins)
expect_contains "$listing" "library: $sampler_lib" "mavplan plugins --plugin-path"
# mavplan_add_plugin hides the plugin's own symbols: only the two entry points are its exports.
if command -v nm >/dev/null; then
  exports=$(nm -DC --defined-only "$sampler_lib")
  expect_contains "$exports" "mavplan_plugin_abi" "exported symbols"
  expect_contains "$exports" "mavplan_plugin_manifest" "exported symbols"
  if grep -q "example::" <<<"$exports"; then fail "the plugin exports its own symbols:"$'\n'"$exports"; fi
fi

step "gaussian_sampler: mavplan plan draws from it"
out=$("$mavplan" plan problems/slalom.yaml --planners planners.yaml --planner rrtstar_gaussian --seed 1 \
  --time-limit 5 --json) || fail "plan with rrtstar_gaussian:"$'\n'"$out"
expect_contains "$out" '"solved": true' "plan rrtstar_gaussian"
expect_contains "$out" '"sampler": "gaussian"' "plan rrtstar_gaussian"
samples=$(json_number "$out" sampler_samples)
[ "${samples:-0}" -gt 0 ] || fail "rrtstar_gaussian drew ${samples:-no} samples from the example sampler"
echo "rrtstar_gaussian: $samples samples from example::GaussianSampler"
# The control: the same planner type without a sampler draws nothing from any plugin.
out=$("$mavplan" plan problems/slalom.yaml --planners planners.yaml --planner rrtstar --seed 1 --json) || true
[ "$(json_number "$out" sampler_samples)" = 0 ] || fail "rrtstar without a sampler reports sampler samples"
# And the type exists only in the example's library: without its directory the config fails.
mkdir -p "$work/no_plugin" && cp planners.yaml "$work/no_plugin/"
set +e
out=$("$mavplan" plan problems/slalom.yaml --planners "$work/no_plugin/planners.yaml" --planner rrtstar_gaussian 2>&1)
status=$?
set -e
[ $status -eq 2 ] || fail "without the example library: exit $status, expected 2:"$'\n'"$out"
expect_contains "$out" "unknown sampler type 'example::GaussianSampler'" "without the example library"

step "gaussian_sampler: a tiny mavplan bench against the ellipsoid sampler"
"$mavplan" bench bench.yaml --out "$work/bench_gaussian" --runs 1 >"$work/bench_gaussian.log" 2>&1 ||
  { cat "$work/bench_gaussian.log"; fail "mavplan bench bench.yaml"; }
csv=$work/bench_gaussian/results.csv
rows=$(csv_rows "$csv" rrtstar_gaussian type sampler sampler_samples)
[ -n "$rows" ] || fail "no rrtstar_gaussian rows in $csv"
[ -n "$(csv_rows "$csv" rrtstar_ellipsoid type)" ] || fail "no rrtstar_ellipsoid rows in $csv"
# Every gaussian run names the sampler and counts samples drawn from it.
while read -r type sampler samples; do
  [ "$type" = "ompl::geometric::RRTstar" ] && [ "$sampler" = gaussian ] && [ "${samples:-0}" -gt 0 ] ||
    fail "a rrtstar_gaussian bench run drew no samples from the example sampler: $type $sampler $samples"
done <<<"$rows"
echo "bench rrtstar_gaussian runs (type sampler samples): $(tr '\n' ';' <<<"$rows")"
expect_contains "$(cat "$work/bench_gaussian/summary.md")" "| rrtstar_gaussian |" "bench summary.md"

step "custom_planner: plan and bench with example::GreedyRRT"
cd "$work/src/custom_planner"
out=$("$mavplan" plan problems/window.yaml --planners planners.yaml --planner greedy_rrt --seed 1 --json) ||
  fail "plan with greedy_rrt:"$'\n'"$out"
expect_contains "$out" '"type": "example::GreedyRRT"' "plan greedy_rrt"
expect_contains "$out" '"solved": true' "plan greedy_rrt"
"$mavplan" bench bench.yaml --out "$work/bench_greedy" --runs 1 >"$work/bench_greedy.log" 2>&1 ||
  { cat "$work/bench_greedy.log"; fail "mavplan bench (custom_planner)"; }
[ "$(csv_rows "$work/bench_greedy/results.csv" greedy_rrt type solved)" = "example::GreedyRRT 1" ] ||
  fail "bench: greedy_rrt did not solve its run:"$'\n'"$(cat "$work/bench_greedy/results.csv")"

step "plan_one_query: the framework as a library"
out=$("$work/src/plan_one_query/build/plan_one_query") || fail "plan_one_query:"$'\n'"$out"
expect_contains "$out" "improved_rrtstar: solved" "plan_one_query"

step "docs/plugins.md: the first-sampler walkthrough, as written"
# Its files are the code blocks marked <!-- sdk-test file: NAME -->; its commands are the ones
# the page shows.
mkdir -p "$work/src/my_sampler"
awk -v dir="$work/src/my_sampler" '
  /^<!-- sdk-test file: .* -->$/ { name = $4; want = 1; next }
  want && /^```/ { inside = 1; want = 0; out = dir "/" name; printf "" > out; next }
  inside && /^```$/ { inside = 0; close(out); next }
  inside { print >> out }
' "$src/docs/plugins.md"
for f in CMakeLists.txt my_sampler.cpp planners.yaml bench.yaml; do
  [ -s "$work/src/my_sampler/$f" ] || fail "docs/plugins.md: no '$f' block for the walkthrough"
done
configure_and_build my_sampler
cd "$work/src/my_sampler"
check=$("$mavplan" plugins --check build/plugins/libmy_sampler.so) || fail "walkthrough: plugins --check"
expect_contains "$check" "sampler  my::SlabSampler" "walkthrough: plugins --check"
cp -r "$prefix/share/mavplan/config/bench/worlds" .
out=$("$mavplan" plan worlds/forest_00.yaml --planners planners.yaml --planner rrtstar_slab --seed 1 --json) ||
  fail "walkthrough: plan:"$'\n'"$out"
expect_contains "$out" '"sampler": "slab"' "walkthrough: plan"
[ "$(json_number "$out" sampler_samples)" -gt 0 ] || fail "walkthrough: no samples from my::SlabSampler"
"$mavplan" bench bench.yaml --out "$work/bench_walkthrough" --runs 1 >"$work/bench_walkthrough.log" 2>&1 ||
  { cat "$work/bench_walkthrough.log"; fail "walkthrough: mavplan bench"; }
while read -r sampler samples; do
  [ "$sampler" = slab ] && [ "${samples:-0}" -gt 0 ] || fail "walkthrough: a bench run drew no samples from it"
done <<<"$(csv_rows "$work/bench_walkthrough/results.csv" rrtstar_slab sampler sampler_samples)"

step "a plugin built against another plugin ABI is refused, naming both versions"
mkdir -p "$work/src/wrong_abi"
cp "$src/tests/plugins/wrong_abi.cpp" "$work/src/wrong_abi/"
cat >"$work/src/wrong_abi/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.22)
project(wrong_abi LANGUAGES CXX)
find_package(mavplan REQUIRED)
mavplan_add_plugin(wrong_abi SOURCES wrong_abi.cpp)
EOF
configure_and_build wrong_abi
set +e
out=$("$mavplan" plugins --check "$work/src/wrong_abi/build/plugins/libwrong_abi.so" 2>&1)
status=$?
set -e
[ $status -eq 2 ] || fail "plugins --check of a wrong-ABI plugin: exit $status, expected 2:"$'\n'"$out"
expect_contains "$out" "was built for plugin ABI $((abi + 100))" "wrong ABI"
expect_contains "$out" "this program uses plugin ABI $abi" "wrong ABI"
# In a plugin directory it is reported and skipped; the other plugins still load.
listing=$("$mavplan" plugins --plugin-path "$work/src/wrong_abi/build/plugins" 2>&1)
expect_contains "$listing" "warning: not loaded: plugin library" "wrong ABI in the search path"
expect_contains "$listing" "sampler  mavplan::EllipsoidSampler" "wrong ABI in the search path"

step "the package refuses an OMPL other than the one mavplan was built with"
mkdir -p "$work/src/other_ompl/fake_ompl"
printf 'set(OMPL_VERSION 9.9.9)\nset(OMPL_INCLUDE_DIRS "")\nset(OMPL_LIBRARIES "")\n' \
  >"$work/src/other_ompl/fake_ompl/omplConfig.cmake"
printf 'cmake_minimum_required(VERSION 3.22)\nproject(other_ompl LANGUAGES CXX)\nfind_package(mavplan REQUIRED)\n' \
  >"$work/src/other_ompl/CMakeLists.txt"
ompl_version=$(sed -n 's/^set(MAVPLAN_OMPL_VERSION "\(.*\)")$/\1/p' "$prefix/lib/cmake/mavplan/mavplanConfig.cmake")
set +e
out=$(cmake -S "$work/src/other_ompl" -B "$work/src/other_ompl/build" -DCMAKE_PREFIX_PATH="$prefix" \
  -Dompl_DIR="$work/src/other_ompl/fake_ompl" 2>&1)
status=$?
set -e
[ $status -ne 0 ] || fail "find_package(mavplan) accepted OMPL 9.9.9"
# CMake wraps long messages: compare with the line breaks folded.
expect_contains "$(tr -s ' \n' ' ' <<<"$out")" \
  "was built against OMPL $ompl_version, but find_package(ompl) found OMPL 9.9.9" "find_package(mavplan) with another OMPL"

echo "sdk: all checks passed"
