#!/usr/bin/env bash
# The soak (issue 16): config/missions/soak.yaml, an hour of simulated flight through the
# long-range corridor and its movers, with the process's resident memory sampled every 5 s and
# every estimator cycle timed; then tools/soak_report.py writes OUT/soak.md (+ soak.svg).
# Usage: tools/soak.sh [SPEED] [OUT]   (SPEED: the simulator's real-time factor, default 4;
#        OUT default runs/soak-<time>). MAVPLAN=path/to/mavplan overrides build/bin/mavplan,
#        MISSION=file another mission (a short one to try the tooling).
set -euo pipefail
cd "$(dirname "$0")/.."
speed=${1:-4}
out=${2:-runs/soak-$(date +%Y%m%d-%H%M%S)}
bin=${MAVPLAN:-build/bin/mavplan}
mkdir -p "$out"
"$bin" fly "${MISSION:-config/missions/soak.yaml}" --speed "$speed" --quiet --out "$out" >"$out/fly.log" 2>&1 &
pid=$!
start=$(date +%s.%N)
echo "t_wall_s,rss_mb" >"$out/rss.csv"
while kill -0 "$pid" 2>/dev/null; do
  rss_kb=$(awk '/^VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  [ -n "$rss_kb" ] && awk -v now="$(date +%s.%N)" -v t0="$start" -v kb="$rss_kb" \
    'BEGIN {printf "%.1f,%.2f\n", now - t0, kb / 1024}' >>"$out/rss.csv"
  sleep 5
done
set +e
wait "$pid"
rc=$?
set -e
echo "soak: mavplan fly exited $rc after $(awk -v now="$(date +%s.%N)" -v t0="$start" 'BEGIN {printf "%.0f", now - t0}') s"
/usr/bin/python3 tools/soak_report.py "$out" "$speed"
