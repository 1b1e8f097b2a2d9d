#!/usr/bin/env bash
# Runs every fuzz target for SECONDS (default 600) or RUNS executions, two at a time, on the
# seed corpora (the DEM fixtures of axel-terrain, rover/scenario JSON and TOML written from
# the presets) and prints libFuzzer's final stats (stat::number_of_executed_units). Crashes
# land in artifacts/<target>/; copy each into crates/axel-terrain/tests/assets/bad/ (DEM
# formats, with its expected error in bad/expected.txt) or tests/fuzz_regressions/ so that
# `cargo test` replays it. Outside CI: needs the nightly toolchain and cargo-fuzz.
set -euo pipefail
cd "$(dirname "$0")"
SECONDS_EACH=${SECONDS_EACH:-600}
A=../crates/axel-terrain/tests/assets
for t in geotiff pds3 esri_ascii npy rover scenario; do mkdir -p corpus/$t artifacts/$t; done
cp -n $A/good/*.tif $A/bad/*.tif corpus/geotiff/ 2>/dev/null || true
cp -n $A/good/*.img $A/bad/*.img corpus/pds3/ 2>/dev/null || true
cp -n $A/good/*.asc $A/bad/*.asc corpus/esri_ascii/ 2>/dev/null || true
cp -n $A/good/*.npy $A/bad/*.npy corpus/npy/ 2>/dev/null || true
cargo +nightly fuzz build
run() {
    cargo +nightly fuzz run "$1" "corpus/$1" -- -max_total_time="$SECONDS_EACH" \
        -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="artifacts/$1/" \
        > "artifacts/$1.log" 2>&1 || echo "$1: libFuzzer exited non-zero (see artifacts/$1.log)"
    grep -E "stat::number_of_executed_units|SUMMARY|panicked" "artifacts/$1.log" | sed "s/^/$1: /"
}
for pair in "geotiff pds3" "esri_ascii npy" "rover scenario"; do
    set -- $pair
    run "$1" & run "$2" & wait
done
