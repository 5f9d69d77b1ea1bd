#!/usr/bin/env bash
# process_bag's whole pipeline on a tiny simulated campus bag: classify -> map -> grids -> plan.
# Fails unless it writes the map (loadable), the three grids as PNG + map_server YAML, the
# Fig. 7/8 pictures, the path, and map metrics against the truth beside the bag that are sane
# (cells scored, precision and recall above 0.8), and prints realtime_factor and peak_rss_mb.
# Usage: process_bag_map.sh BIN_DIR WORK_DIR
set -euo pipefail
bin="$1"
work="$2"
# A model from one short drive, judged on another (test/scripts/campus_fixture.sh).
# shellcheck source=campus_fixture.sh
source "$(dirname "${BASH_SOURCE[0]}")/campus_fixture.sh"
campus_fixture "$bin" "$work" 30
# The robot starts at about (-71, -48) facing +x and drives 16 m: a goal back on the street.
rc=0
out=$("$bin/process_bag" --bag "$work/test/campus.bag" --model "$work/model" --mode fixed \
        --scans-per-sweep 75 --out-dir "$work/map" --goal -65,-49 --quiet) || rc=$?
echo "$out"
get() { sed -n "s/^$1: //p" <<<"$out"; }
status=0
fail() { echo "FAIL: $*"; status=1; }
[ "$rc" -eq 0 ] || fail "process_bag exited with $rc"
for f in map.vmap vegetation.png vegetation.yaml elevation.png elevation.yaml cost.png cost.yaml \
         vegetation_map.png path_over_map.png path.csv figures.txt metrics.txt; do
  [ -s "$work/map/$f" ] || fail "no $f written"
done
for y in vegetation elevation cost; do
  for k in image resolution origin negate occupied_thresh free_thresh mode; do
    grep -q "^$k: " "$work/map/$y.yaml" 2>/dev/null || fail "$y.yaml lacks $k"
  done
done
[ "$(get map_frame)" = map ] || fail "map frame '$(get map_frame)', expected map (the bag has map <- odom)"
cells=$(get map_cells)
[ "${cells:-0}" -ge 1000 ] || fail "only ${cells:-0} map cells scored"
awk -v p="$(get map_precision)" -v r="$(get map_recall)" 'BEGIN { exit !(p > 0.8 && r > 0.8) }' ||
  fail "map precision $(get map_precision) / recall $(get map_recall) not above 0.8"
grep -q '^map_precision: ' "$work/map/metrics.txt" || fail "metrics.txt lacks map_precision"
[ "$(get plan_status)" = solved ] || fail "plan status '$(get plan_status)'"
[ "$(sed -n 2p "$work/map/path.csv")" = "x,y,yaw" ] || fail "path.csv header"
[ -n "$(get realtime_factor)" ] || fail "no realtime_factor"
[ -n "$(get peak_rss_mb)" ] || fail "no peak_rss_mb"
[ $status -eq 0 ] && echo "process_bag map, grids, path and metrics: ok"
exit $status
