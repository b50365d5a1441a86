#!/usr/bin/env bash
# The test command of README.md (and of CI, via .ci/run):
#   1. create or update the Python venv of the cross-checks from python-checks/requirements.txt;
#   2. cargo build --release --workspace --tests, then cargo test --release --workspace (one feature
#      resolution and one profile, release, so dependencies such as polars are compiled once);
#   3. the regression gate: run the CI suite (datasets-spec/suites/ci.toml) and compare it with the
#      committed baseline reports/baselines/ci (exit 1 on a figure beyond its tolerance);
#   4. the Python package (python/): maturin build --release into the same CARGO_TARGET_DIR, pip
#      install of the wheel into the venv, pytest python/tests;
#   5. pytest python-checks, when python-checks/tests holds tests.
# Environment: CARGO_TARGET_DIR (default ~/.cache/meshbench/target), MESHBENCH_VENV (default
# ~/.cache/meshbench/venv). Tests that need ../shared skip with a message when it is absent,
# except when MESHBENCH_REQUIRE_SHARED=1 (set here when CI is set): then a missing ../shared fails.
# Under CI, Chromium (for the dashboard test) is installed from Debian's packages when missing and
# MESHBENCH_REQUIRE_CHROMIUM=1 makes its absence a failure too.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/meshbench/target}"
venv="${MESHBENCH_VENV:-$HOME/.cache/meshbench/venv}"
requirements=python-checks/requirements.txt

step() { printf '\n== %s\n' "$*" >&2; }

if [ -n "${CI:-}" ]; then
    export MESHBENCH_REQUIRE_SHARED=1 MESHBENCH_REQUIRE_CHROMIUM=1
    if ! command -v chromium > /dev/null 2>&1; then
        step "installing chromium from Debian's packages (dashboard test)"
        (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium > /dev/null) >&2
    fi
fi

step "python venv at $venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
# Reinstall only when requirements.txt changed since the last successful install.
stamp="$venv/.meshbench-requirements.sha256"
want="$(sha256sum "$requirements" | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null || true)" != "$want" ]; then
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$requirements"
    printf '%s\n' "$want" > "$stamp"
else
    echo "up to date with $requirements" >&2
fi

step "cargo build --release --workspace --tests (CARGO_TARGET_DIR=$CARGO_TARGET_DIR)"
cargo build --release --workspace --tests

step "cargo test --release --workspace"
cargo test --release --workspace

step "regression gate: meshbench run datasets-spec/suites/ci.toml vs reports/baselines/ci"
meshbench="$CARGO_TARGET_DIR/release/meshbench"
ci_out=reports/_scratch/ci
rm -rf "$ci_out"
set +e
"$meshbench" run datasets-spec/suites/ci.toml --out "$ci_out" --no-progress > /dev/null
status=$?
set -e
# Exit 1 = some meshes failed: they are rows of the record and the `failed` figures carry them
# into the comparison, which decides. Exit 2 = the run itself could not be made.
if [ "$status" -gt 1 ]; then
    exit "$status"
fi
"$meshbench" compare reports/baselines/ci "$ci_out" --markdown "$ci_out/compare.md"

step "python package: maturin build --release, pip install, pytest python/tests"
# maturin is a build tool of the package, not a cross-check reference: pinned here, installed once.
maturin_version=1.16.0
if [ "$("$venv/bin/python" -m maturin --version 2>/dev/null || true)" != "maturin $maturin_version" ]; then
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "maturin==$maturin_version"
fi
wheels="$CARGO_TARGET_DIR/wheels"
rm -rf "$wheels"
# Same target dir and release profile as the workspace build above: only pyo3, numpy and the
# extension itself are compiled here.
"$venv/bin/python" -m maturin build --release --quiet --manifest-path python/Cargo.toml --out "$wheels"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$wheels"/meshbench-*.whl
"$venv/bin/python" -m pytest -p no:cacheprovider python/tests

step "pytest python-checks"
if [ -d python-checks/tests ]; then
    set +e
    # no cache folder in the repo; the cross-check tests find meshbench in $CARGO_TARGET_DIR/release
    "$venv/bin/python" -m pytest -p no:cacheprovider python-checks
    status=$?
    set -e
    # pytest exit code 5 = no tests collected: nothing to check yet, not a failure.
    if [ "$status" -eq 5 ]; then
        echo "pytest: no tests collected in python-checks (exit 5), skipping" >&2
    elif [ "$status" -ne 0 ]; then
        exit "$status"
    fi
else
    echo "python-checks/tests does not exist, skipping pytest" >&2
fi

step "all tests passed"
