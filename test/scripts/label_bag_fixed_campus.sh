#!/usr/bin/env bash
# label_bag --mode fixed on a campus bag (Powerbot, LMS fixed at -20 deg): the bag path of the
# one scan front end segments fixed-tilt sweeps, the labeller labels the street the robot drives
# on, and nothing is dropped for tf. Fails unless sweeps and street samples come out.
# Usage: label_bag_fixed_campus.sh BIN_DIR WORK_DIR
set -euo pipefail
bin="$1"
work="$2"
rm -rf "$work" && mkdir -p "$work"
"$bin/simulate" --scenario campus --seed 3 --duration 40 --output "$work" --quiet >/dev/null
"$bin/train_vibration" --scenario vibration --seeds 3 --grid -2,2,0,8 --grid-step 2 \
  --search-samples 600 --output "$work/vib" >/dev/null 2>&1
out=$("$bin/label_bag" --bag "$work/campus.bag" --model "$work/vib" --mode fixed \
        --scans-per-sweep 75 --output "$work/set.csv" 2>/dev/null)
echo "$out"
get() { sed -n "s/^$1: //p" <<<"$out"; }
sweeps=$(get sweeps)
street=$(get samples_street)
no_tf=$(get scans_without_tf)
mode=$(get mode)
status=0
[ "$mode" = fixed ] || { echo "FAIL: mode '$mode', expected fixed"; status=1; }
[ "${sweeps:-0}" -ge 10 ] || { echo "FAIL: only ${sweeps:-0} sweeps"; status=1; }
[ "${street:-0}" -ge 100 ] || { echo "FAIL: only ${street:-0} street samples"; status=1; }
[ "${no_tf:-1}" -le 2 ] || { echo "FAIL: $no_tf scans without tf"; status=1; }
[ -s "$work/set.csv" ] || { echo "FAIL: no training set written"; status=1; }
[ $status -eq 0 ] && echo "label_bag --mode fixed on a campus bag: ok"
exit $status
