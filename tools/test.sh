#!/usr/bin/env bash
# Quick start, the test suite: installs what is missing, builds and runs every test (CTest +
# GoogleTest). Usage: tools/test.sh [release|asan|tsan]  (default release)
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}
bash tools/deps.sh
bash tools/build.sh "$preset"
case "$preset" in release) dir=build ;; *) dir=build-$preset ;; esac
start=$(date +%s)
# halt_on_error: a sanitizer finding fails the test rather than scrolling by. Slow unwinding:
# Debian's OMPL has no frame pointers, and the leak suppressions need whole stacks to match.
ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:fast_unwind_on_malloc=0} \
LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/lsan.supp:print_suppressions=0} \
UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1} \
TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:suppressions=$PWD/tests/tsan.supp} \
  ctest --test-dir "$dir" --output-on-failure -j "$(nproc)"
echo "tests ($preset): $(( $(date +%s) - start )) s"
