#!/usr/bin/env bash
# Runs every fuzz target for SECONDS_EACH seconds (default 600), or RUNS executions when RUNS
# is set, two at a time, on the corpora kept in corpus/<target>/ (seeds: the DEM fixtures of
# axel-terrain, rover/scenario files, plan.json and obstacle GeoJSON of the planner, SLCAN
# lines; plus what earlier runs found interesting, which libFuzzer adds there: commit it) and
# prints libFuzzer's final stats (stat::number_of_executed_units) and the corpus size. Crashes
# land in artifacts/<target>/; copy each into crates/axel-terrain/tests/assets/bad/ (DEM
# formats, with its expected error in bad/expected.txt) or tests/fuzz_regressions/ so that
# `cargo test` replays it. Outside CI: needs the nightly toolchain and cargo-fuzz.
set -euo pipefail
cd "$(dirname "$0")"
SECONDS_EACH=${SECONDS_EACH:-600}
TARGETS="geotiff pds3 esri_ascii npy rover scenario plan_json obstacles_geojson slcan_lines"
for t in $TARGETS; do mkdir -p corpus/$t artifacts/$t; done
LIMIT="-max_total_time=$SECONDS_EACH"
[ -n "${RUNS:-}" ] && LIMIT="-runs=$RUNS"
cargo +nightly fuzz build
run() {
    cargo +nightly fuzz run "$1" "corpus/$1" -- "$LIMIT" \
        -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="artifacts/$1/" \
        > "artifacts/$1.log" 2>&1 || echo "$1: libFuzzer exited non-zero (see artifacts/$1.log)"
    grep -E "stat::number_of_executed_units|SUMMARY|panicked" "artifacts/$1.log" | sed "s/^/$1: /"
    echo "$1: corpus $(ls "corpus/$1" | wc -l) files"
}
for pair in "geotiff pds3" "esri_ascii npy" "rover scenario" "plan_json obstacles_geojson" "slcan_lines"; do
    for t in $pair; do run "$t" & done
    wait
done
