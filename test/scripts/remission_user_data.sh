#!/usr/bin/env bash
# Users' own data (issue #14): train_remission on a labelled CSV with --feature-box warns per
# axis about samples outside the box (here: incidence written in degrees), and
# evaluate_remission --model --test-set scores a saved model on a labelled CSV without any
# simulated world; flipping the CSV's labels must wreck the scores (the labels are read).
# Usage: remission_user_data.sh BIN_DIR WORK_DIR
set -euo pipefail
bin="$1"
work="$2"
# shellcheck source=campus_fixture.sh
source "$(dirname "${BASH_SOURCE[0]}")/campus_fixture.sh"
campus_fixture "$bin" "$work" 20
"$bin/process_bag" --bag "$work/test/campus.bag" --mode fixed --scans-per-sweep 75 --no-map \
  --truth-training-set "$work/test.csv" --quiet >/dev/null
status=0
fail() { echo "FAIL: $*"; status=1; }
get() { sed -n "s/^$1: //p" <<<"$2" | tail -n 1; }
# col FILE NAME: 1-based index of a header column.
col() { head -n 1 "$1" | tr ',' '\n' | grep -nx "$2" | cut -d: -f1; }
train=(--search-samples 500 --train-samples 3000 --log2-l -3:-3 --log2-c 3:3)
box="0:80,0:1.5708,0:100000"

out=$("$bin/train_remission" --input "$work/train.csv" --output "$work/model" --feature-box "$box" \
        "${train[@]}" 2>"$work/train.err") || fail "train_remission on a good set failed: $(cat "$work/train.err")"
[ "$(get samples_outside_box "$out")" = 0 ] || fail "good set: samples_outside_box $(get samples_outside_box "$out")"
grep -q "outside the feature box" "$work/train.err" && fail "good set: warned about the box"

# The same set with incidence in degrees: most samples leave the box on the incidence axis.
ci=$(col "$work/train.csv" incidence)
awk -F, -v OFS=, -v c="$ci" 'NR > 1 { $c = $c * 57.29578 } { print }' "$work/train.csv" >"$work/deg.csv"
rc=0
out=$("$bin/train_remission" --input "$work/deg.csv" --output "$work/model_deg" --feature-box "$box" \
        "${train[@]}" 2>"$work/deg.err") || rc=$?
echo "$out"
cat "$work/deg.err"
n_out=$(get samples_outside_box "$out")
[ -n "$n_out" ] && [ "$n_out" -gt 0 ] || fail "degrees: samples_outside_box '$n_out'"
grep -q "WARNING: .* outside the feature box" "$work/deg.err" || fail "degrees: no warning"
grep -q "incidence \[rad\]: [0-9]* below 0, [1-9][0-9]* above 1.5708" "$work/deg.err" ||
  fail "degrees: the warning does not name the incidence axis"
grep -q "^grid " <<<"$out" && fail "grid-search progress went to stdout"
[ "$rc" -eq 0 ] || [ "$rc" -eq 1 ] || fail "degrees: exit status $rc"

# A saved model on a labelled CSV: no world simulated, the same figures printed.
out=$("$bin/evaluate_remission" --model "$work/model" --test-set "$work/test.csv" --quiet) ||
  fail "evaluate_remission --test-set failed"
echo "$out"
grep -q "^test_set: $work/test.csv" <<<"$out" || fail "no test_set line"
pts=$(get test_points "$out")
[ -n "$pts" ] && [ "$pts" -gt 100 ] || fail "test_points '$pts'"
p=$(get remission_precision "$out")
r=$(get remission_recall "$out")
awk -v p="$p" -v r="$r" 'BEGIN { exit !(p > 0.8 && r > 0.8) }' || fail "precision $p / recall $r"
grep -q "^time_baselines_s" <<<"$out" || fail "no timing lines"

cl=$(col "$work/test.csv" label)
awk -F, -v OFS=, -v c="$cl" 'NR > 1 { $c = 1 - $c } { print }' "$work/test.csv" >"$work/flipped.csv"
out=$("$bin/evaluate_remission" --model "$work/model" --test-set "$work/flipped.csv" --quiet) ||
  fail "evaluate_remission on flipped labels failed"
pf=$(get remission_accuracy "$out")
awk -v a="$pf" 'BEGIN { exit !(a < 0.5) }' || fail "flipped labels still score accuracy $pf"
# A malformed CSV is an error, not a crash.
printf 'range,incidence,remission,label\n1.0,0.2,abc,1\n' >"$work/bad.csv"
rc=0
"$bin/evaluate_remission" --model "$work/model" --test-set "$work/bad.csv" --quiet >/dev/null 2>"$work/bad.err" || rc=$?
[ "$rc" -eq 1 ] || fail "malformed CSV: exit status $rc"
grep -q "bad.csv" "$work/bad.err" || fail "malformed CSV: the error does not name the file"
[ "$status" -eq 0 ] && echo "remission_user_data: ok"
exit "$status"
