#!/usr/bin/env bash
# Longer runs of the reader fuzz targets (mesh/tests/fuzz_readers.rs) and of the SIGKILL test of
# interrupted runs (harness/tests/hostile.rs). CI runs both bounded (64 cases per reader, 6 kills).
#   scripts/fuzz.sh [CASES_PER_READER] [KILL_ROUNDS]      defaults: 20000 and 40
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/meshbench/target}"
FUZZ_CASES="${1:-20000}" cargo test --release -p mesh --test fuzz_readers
KILL_ROUNDS="${2:-40}" KILL_SEED="${KILL_SEED:-$RANDOM}" cargo test --release -p harness --test hostile a_run_killed
