# Sourced by the tool tests: the small campus fixture they share.
# campus_fixture BIN WORK TEST_SECONDS: a remission model WORK/model from one short drive (campus
# seed 4, truth-labelled points WORK/train.csv, one SVM grid point) and a test drive on another
# world, WORK/test/campus.bag (campus seed 1, TEST_SECONDS long) with its truth beside it.
campus_fixture() {
  local bin="$1" work="$2" seconds="$3"
  rm -rf "$work" && mkdir -p "$work/train" "$work/test"
  "$bin/simulate" --scenario campus --seed 4 --duration 25 --output "$work/train" --quiet >/dev/null
  "$bin/process_bag" --bag "$work/train/campus.bag" --mode fixed --scans-per-sweep 75 --no-map \
    --truth-training-set "$work/train.csv" --quiet >/dev/null
  "$bin/train_remission" --input "$work/train.csv" --output "$work/model" --search-samples 500 \
    --train-samples 3000 --log2-l -3:-3 --log2-c 3:3 >/dev/null 2>&1
  "$bin/simulate" --scenario campus --seed 1 --duration "$seconds" --output "$work/test" --quiet >/dev/null
}
