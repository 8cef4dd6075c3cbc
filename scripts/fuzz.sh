#!/usr/bin/env bash
# Runs the cargo-fuzz target `scenario` (panto_core::Scenario::validate + simulate) for a number
# of seconds and prints how many inputs it tried.
#
#   scripts/fuzz.sh [SECONDS] [extra libFuzzer args...]      (default 60 s)
#
# Needs cargo-fuzz (`cargo install cargo-fuzz`). cargo-fuzz passes nightly-only flags to rustc;
# on a stable toolchain RUSTC_BOOTSTRAP=1 lets it. The sanitizer is off: the core forbids unsafe
# code, so AddressSanitizer finds nothing there, while debug assertions (overflow checks) stay
# on and libFuzzer still reports every panic as a crash. Crashing inputs land in
# fuzz/artifacts/scenario/; replay one with `scripts/fuzz.sh 0 fuzz/artifacts/scenario/<file>`.
# fuzz/known/ keeps the inputs of crashes found and fixed (TESTING.md), for replay:
#   scripts/fuzz.sh 0 fuzz/known/*
set -euo pipefail

seconds="${1:-60}"
shift || true
# Paths given for replay are taken from where the script was called, before the cd below.
args=()
for a in "$@"; do
    if [[ -e "$a" ]]; then args+=("$(realpath "$a")"); else args+=("$a"); fi
done
set -- "${args[@]+"${args[@]}"}"
cd "$(dirname "$0")/../fuzz"
mkdir -p corpus/scenario
export RUSTC_BOOTSTRAP=1

if [[ "$seconds" == 0 ]]; then
    exec cargo fuzz run --sanitizer none scenario "$@"
fi

log="$(mktemp)"
trap 'rm -f "$log"' EXIT
set +e
cargo fuzz run --sanitizer none scenario corpus/scenario -- \
    -max_total_time="$seconds" -print_final_stats=1 "$@" 2>&1 | tee "$log"
status="${PIPESTATUS[0]}"
set -e
runs="$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -Eo '[0-9]+$' | tail -1)"
echo "fuzz: ${seconds} s, ${runs:-unknown} inputs tried, exit status ${status}" \
     "($([[ $status == 0 ]] && echo 'no crash' || echo 'CRASH: see fuzz/artifacts/scenario/'))"
exit "$status"
