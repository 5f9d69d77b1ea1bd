#!/usr/bin/env bash
# rviz/vegetation_nav.rviz renders under Xvfb (software GL) with a processed campus bag and the
# map process_bag wrote (map.bag), tf only from the bag: the screenshot is not blank and shows both green (vegetation)
# and blue (street) map cubes. Prints rviz_colours, rviz_green_pixels, rviz_blue_pixels.
# Usage: rviz_render.sh BIN_DIR WORK_DIR [OUT.png]
set -euo pipefail
bin="$1"
work="$2"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
# shellcheck source=campus_fixture.sh
source "$root/test/scripts/campus_fixture.sh"
campus_fixture "$bin" "$work" 40
"$bin/process_bag" --bag "$work/test/campus.bag" --model "$work/model" --mode fixed \
  --scans-per-sweep 75 --output "$work/classified.bag" --out-dir "$work/map" --quiet >/dev/null
[ -s "$work/map/map.bag" ] || { echo "FAIL: process_bag wrote no map.bag"; exit 1; }
png="${3:-$work/rviz.png}"
# Only tf from the classified bag: the classified cloud is blue/green too, and the test is
# about the map's cells.
RVIZ_SNAPSHOT_TOPICS="/tf /tf_static" \
  "$root/scripts/rviz_snapshot" "$work/classified.bag" "$png" 10 12 "$work/map/map.bag"
# Colour histogram: "count: (r,g,b...) #hex name" per colour.
hist="$work/histogram.txt"
/usr/bin/convert "$png" -format %c histogram:info:- >"$hist"
read -r colours green blue < <(awk '
  { n = $1 + 0; s = $0; sub(/^[^(]*\(/, "", s); sub(/\).*/, "", s); split(s, c, ",");
    r = c[1] + 0; g = c[2] + 0; b = c[3] + 0; k++
    if (g > 90 && g > 2 * r && g > 2 * b) gr += n
    if (b > 90 && b > 2 * r && b > 2 * g) bl += n }
  END { printf "%d %d %d\n", k, gr, bl }' "$hist")
echo "rviz_colours: $colours"
echo "rviz_green_pixels: $green"
echo "rviz_blue_pixels: $blue"
status=0
[ "$colours" -gt 50 ] || { echo "FAIL: the screenshot is (nearly) blank: $colours colours"; status=1; }
[ "$green" -gt 500 ] || { echo "FAIL: no green (vegetation) map cells: $green pixels"; status=1; }
[ "$blue" -gt 500 ] || { echo "FAIL: no blue (street) map cells: $blue pixels"; status=1; }
exit "$status"
