#!/usr/bin/env bash
# The main job: build meshbench (release) and run `meshbench reproduce` on the builtin corpus, which
# needs no data: every suite of datasets-spec/suites/ (Table 1, Table 2, Table S1, the ablation, the
# CI suite), one run folder each (record.json, rows.csv/.parquet, summary.md), OUT/tables.md and the
# dashboard OUT/dashboard/index.html. Usage: scripts/main.sh [OUT_DIR]   (default reports/_scratch/main)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/meshbench/target}"
out="${1:-reports/_scratch/main}"

cargo build --release --workspace --tests  # the same build as scripts/test.sh: polars is compiled once for both
meshbench="$CARGO_TARGET_DIR/release/meshbench"

"$meshbench" reproduce --out "$out" --no-progress
# The readable result: every suite's summary table (also in $out/tables.md).
cat "$out/tables.md"
echo "reports in $out (open $out/dashboard/index.html in a browser)" >&2
