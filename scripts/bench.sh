#!/usr/bin/env bash
# The whole benchmark set, written to reports/bench/: tokenize (throughput, one-mesh encode, Table 1
# wall time over 5 runs) and eval (per-mesh SI / topology / CD/HD against PyMeshLab, trimesh and
# scipy in the same run, whole-corpus passes, 500 pairs end to end), each as Markdown + JSON; then
# regenerates the README's benchmark table from the JSON (scripts/bench_readme.py).
# Budget: under 10 minutes on the 2-core machine when idle.
#
# Environment: CARGO_TARGET_DIR (default ~/.cache/meshbench/target) or MESHBENCH_BIN; MESHBENCH_PYTHON, or
# MESHBENCH_VENV (default ~/.cache/meshbench/venv, the venv scripts/test.sh makes) for the Python
# tools; CORPUS (default ../shared/corpus/obj).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/meshbench/target}"
corpus="${CORPUS:-../shared/corpus/obj}"
out=reports/bench
mkdir -p "$out"
# MESHBENCH_BIN: an already built binary (skips the build).
if [ -n "${MESHBENCH_BIN:-}" ]; then
    mb="$MESHBENCH_BIN"
else
    cargo build --release --workspace --tests --quiet
    mb="$CARGO_TARGET_DIR/release/meshbench"
fi
start=$(date +%s)
stamp() { printf '%s\n\n' "Command: \`$*\` ($(git rev-parse --short HEAD 2>/dev/null || echo unknown), $(date -u +%Y-%m-%dT%H:%MZ), load average $(cut -d' ' -f1-3 /proc/loadavg))"; }

{ stamp meshbench bench tokenize --corpus "$corpus" --table1-runs 5 --json "$out/tokenize.json"
  "$mb" bench tokenize --corpus "$corpus" --table1-runs 5 --json "$out/tokenize.json"; } > "$out/tokenize.md.tmp"
mv "$out/tokenize.md.tmp" "$out/tokenize.md"

{ stamp meshbench bench eval --corpus "$corpus" --runs 21 --fresh 5 --passes 3 --json "$out/eval.json"
  "$mb" bench eval --corpus "$corpus" --runs 21 --fresh 5 --passes 3 --json "$out/eval.json"; } > "$out/eval.md.tmp"
mv "$out/eval.md.tmp" "$out/eval.md"

python3 scripts/bench_readme.py
echo "bench.sh: $(( $(date +%s) - start )) s; outputs in $out/, README table regenerated" >&2
