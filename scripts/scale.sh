#!/usr/bin/env bash
# Scale measurement of README.md ("Scale"): a synthetic corpus of the shared corpus's 1,500
# meshes x 20 jittered copies (30,000 meshes, ~1.5 GB of OBJ, written to $WORK, not the repo),
# then one suite on its first 1,500 / 7,500 / 30,000 meshes with /usr/bin/time -v: wall time
# should grow linearly and the peak RSS stay flat (rows are streamed to disk).
# Usage: scripts/scale.sh [SUITE] [WORK]   (defaults: datasets-spec/suites/table1.toml, /tmp/meshbench-scale)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/meshbench/target}"
suite="${1:-datasets-spec/suites/table1.toml}"
work="${2:-/tmp/meshbench-scale}"
cargo build --release --workspace --tests  # the same build as scripts/test.sh: polars is compiled once for both
meshbench="$CARGO_TARGET_DIR/release/meshbench"
mkdir -p "$work"
if [ ! -d "$work/corpus/copy-019" ]; then
    "$meshbench" corpus jitter --from datasets-spec/corpora/shared-cc0.toml --copies 20 --out "$work/corpus" --no-progress
fi
# Corpus specs for the three sizes: copy 0, copies 0-4, all 20 copies.
printf 'kind = "dir"\npath = "%s"\nglob = "copy-000/*.obj"\n' "$work/corpus" > "$work/n1500.toml"
printf 'kind = "dir"\npath = "%s"\nglob = "copy-00[0-4]/*.obj"\n' "$work/corpus" > "$work/n7500.toml"
printf 'kind = "dir"\npath = "%s"\nglob = "copy-*/*.obj"\n' "$work/corpus" > "$work/n30000.toml"
printf '| meshes | wall s | user+sys s | peak RSS MB | rows |\n|---:|---:|---:|---:|---:|\n'
for n in 1500 7500 30000; do
    out="$work/run-$n"
    /usr/bin/time -v "$meshbench" run "$suite" --corpus "$work/n$n.toml" --out "$out" --no-progress \
        > "$work/run-$n.stdout" 2> "$work/run-$n.time" || true
    wall=$(python3 -c "import json;print(round(json.load(open('$out/timing.json'))['wall_seconds'],1))")
    cpu=$(awk -F': ' '/User time/{u=$2} /System time/{s=$2} END{printf "%.1f", u+s}' "$work/run-$n.time")
    rss=$(awk -F': ' '/Maximum resident/{printf "%.0f", $2/1024}' "$work/run-$n.time")
    rows=$(python3 -c "import json;print(json.load(open('$out/record.json'))['rows']['count'])")
    printf '| %s | %s | %s | %s | %s |\n' "$n" "$wall" "$cpu" "$rss" "$rows"
done
