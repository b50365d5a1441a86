"""Fixtures of the Python package tests: the meshbench CLI (the reference the package must equal),
the builtin corpus written as OBJ by that CLI, and ../shared when present."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
SHARED = REPO.parent / "shared"


def find_cli() -> Path:
    """$MESHBENCH_BIN, else $CARGO_TARGET_DIR/release/meshbench, else ~/.cache/meshbench/target."""
    candidates = []
    if os.environ.get("MESHBENCH_BIN"):
        candidates.append(Path(os.environ["MESHBENCH_BIN"]))
    if os.environ.get("CARGO_TARGET_DIR"):
        candidates.append(Path(os.environ["CARGO_TARGET_DIR"]) / "release" / "meshbench")
    candidates.append(Path.home() / ".cache" / "meshbench" / "target" / "release" / "meshbench")
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    pytest.fail("meshbench CLI not found (tried " + ", ".join(map(str, candidates)) + "); build it with cargo build --release")


def run_cli(cli: Path, args: list[str], ok_codes=(0,)) -> str:
    p = subprocess.run([str(cli), *args], capture_output=True, text=True)
    assert p.returncode in ok_codes, f"meshbench {' '.join(args)} exited {p.returncode}: {p.stderr[-2000:]}"
    return p.stdout


def json_lines(text: str) -> list[dict]:
    return [json.loads(line) for line in text.splitlines() if line.strip()]


@pytest.fixture(scope="session")
def cli() -> Path:
    return find_cli()


@pytest.fixture(scope="session")
def builtin_dir(cli, tmp_path_factory) -> Path:
    """The builtin corpus as OBJ files (`meshbench corpus builtin`)."""
    d = tmp_path_factory.mktemp("builtin")
    run_cli(cli, ["corpus", "builtin", "--out", str(d)])
    return d


@pytest.fixture(scope="session")
def builtin_files(builtin_dir) -> list[Path]:
    files = sorted(builtin_dir.glob("*.obj"))
    assert len(files) >= 48
    return files
