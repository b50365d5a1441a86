"""The package equals the meshbench CLI: `tokenize --json` and `check --json` on the builtin
corpus (every registered tokenizer, both protocols; every check mode), `eval`'s rows on the
builtin corpus against its perturbations, and — when ../shared is present — every golden token
sequence of the authors' code, token for token."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

import meshbench
from conftest import SHARED, json_lines, run_cli


@pytest.mark.parametrize("protocol", ["reference", "common"])
def test_tokenize_equals_the_cli_json_on_the_builtin_corpus(cli, builtin_files, protocol):
    meshes = [meshbench.load(f) for f in builtin_files]
    for name in meshbench.tokenizers():
        want = json_lines(run_cli(cli, ["tokenize", "--tokenizer", name, "--protocol", protocol, "--json", *map(str, builtin_files)], ok_codes=(0, 1)))
        assert len(want) == len(builtin_files)
        got = meshbench.tokenize_many(meshes, tokenizer=name, protocol=protocol, on_error="return")
        for f, w, g in zip(builtin_files, want, got):
            if "error" in w:
                assert isinstance(g, ValueError), (name, f.name, w)
                continue
            assert g.to_json() == w, (name, protocol, f.name)
            # Silksong's reference decoder is lossy: not every edge graph comes back (as in its goldens).
            assert g.round_trip or name == "silksong", (name, f.name)


def test_the_builtin_corpus_in_memory_equals_its_obj_files(builtin_files):
    by_name = dict(meshbench.builtin())
    assert sorted(by_name) == sorted(f.stem for f in builtin_files)
    for f in builtin_files[::5]:
        m = meshbench.load(f)
        np.testing.assert_array_equal(m.faces, by_name[f.stem].faces)
        np.testing.assert_array_equal(m.vertices, by_name[f.stem].vertices)


@pytest.mark.parametrize("flags,kwargs", [([], {}), (["--no-weld"], {"weld": "none"}), (["--pymeshlab-compat"], {"weld": "pymeshlab-compat"}), (["--weld", "pymeshlab"], {"weld": "pymeshlab"}),
                                          (["--si-mode", "exact"], {"si_mode": "exact"}), (["--pairs"], {"pairs": True})])
def test_check_equals_the_cli_json_on_the_builtin_corpus(cli, builtin_files, flags, kwargs):
    want = json_lines(run_cli(cli, ["check", "--json", "--no-progress", *flags, *map(str, builtin_files)]))
    got = meshbench.check_many([str(f) for f in builtin_files], **kwargs)
    for w, g in zip(want, got, strict=True):
        assert w.pop("status") == "ok"
        w.pop("file")
        assert list(g) == list(w), "same keys in the same order"
        assert g == w


def read_rows(path: Path) -> list[dict]:
    with path.open() as fh:
        return list(csv.DictReader(fh))


def same(csv_value: str, ours) -> bool:
    if ours is None:
        return csv_value == ""
    if isinstance(ours, str):
        return csv_value == ours
    if isinstance(ours, bool):
        return csv_value.lower() == str(ours).lower()
    if isinstance(ours, float):
        return math.isclose(float(csv_value), ours, rel_tol=1e-12, abs_tol=1e-15)
    return int(csv_value) == ours


def test_evaluate_equals_the_cli_eval_rows_on_the_builtin_corpus(cli, builtin_dir, builtin_files, tmp_path):
    """`meshbench eval --gt DIR --pred KIND=DIR …` with today's default options vs evaluate_many."""
    perturbed = tmp_path / "perturbed"
    run_cli(cli, ["perturb", "--in", str(builtin_dir), "--out", str(perturbed)])
    kinds = sorted(p.name for p in perturbed.iterdir() if p.is_dir())
    assert len(kinds) >= 3
    out = tmp_path / "eval"
    args = ["eval", "--gt", str(builtin_dir), "--out", str(out)]
    for k in kinds:
        args += ["--pred", f"{k}={perturbed / k}"]
    run_cli(cli, args, ok_codes=(0, 1))
    rows = read_rows(out / "rows.csv")
    ok_rows = [r for r in rows if r["status"] == "ok"]
    assert len(ok_rows) >= len(builtin_files) * len(kinds) // 2
    pairs, stems = [], []
    for r in ok_rows:
        pairs.append((r["gt_file"], r["pred_file"]))
        stems.append(r["stem"])
    got = meshbench.evaluate_many(pairs, stems=stems)
    compared = 0
    for r, g in zip(ok_rows, got):
        for key, ours in g.items():
            if key in r:
                assert same(r[key], ours), (r["method"], r["stem"], key, r[key], ours)
                compared += 1
    assert compared >= len(ok_rows) * 20
    # a few rows through the single form too
    for r in ok_rows[:: max(1, len(ok_rows) // 5)]:
        g = meshbench.evaluate(r["gt_file"], r["pred_file"], stem=r["stem"])
        assert same(r["cd"], g["cd"]) and same(r["hd"], g["hd"])


# Golden JSON suffix -> (tokenizer, field holding the sequence), as harness/tests/table1.rs.
GOLDEN_SUFFIXES = [
    (".nautilus_v1_continuous.json", "nautilus", "codes"),
    (".nautilus.json", "nautilus-release", "codes"),
    (".amt.json", "amt", "tokens"),
    (".edgerunner.json", "edgerunner", "tokens"),
    (".bpt.json", "bpt", "codes"),
]


def goldens():
    root = SHARED / "golden"
    out = []
    for sub in ["synthetic", "corpus"]:
        for f in sorted((root / sub).glob("*.json")):
            for suffix, tok, field in GOLDEN_SUFFIXES:
                if f.name.endswith(suffix):
                    out.append((f, f.with_name(f.name[: -len(suffix)] + ".obj"), tok, field))
                    break
    return out


def test_tokenize_equals_every_golden_token_for_token():
    if not (SHARED / "golden").is_dir():
        print(f"SKIP golden parity: {SHARED / 'golden'} is absent")
        return
    cases = goldens()
    assert len(cases) >= 100
    failures = []
    with_ids = 0
    for golden, obj, tok, field in cases:
        g = json.loads(golden.read_text())
        enc = meshbench.tokenize(str(obj), tokenizer=tok)
        if enc.tokens.tolist() != g[field]:
            failures.append(f"{golden.name}: tokens differ")
        if enc.n_faces != g["n_faces"] or abs(enc.compression_ratio - g["ratio"]) > 1e-12:
            failures.append(f"{golden.name}: faces {enc.n_faces} vs {g['n_faces']}, ratio {enc.compression_ratio} vs {g['ratio']}")
        if "model_input_ids" in g:
            ids = meshbench.tokenize(str(obj), tokenizer=tok, model_input=True).model_input_ids
            if ids.tolist() != g["model_input_ids"]:
                failures.append(f"{golden.name}: model_input_ids differ")
            with_ids += 1
    assert not failures, "\n".join(failures)
    assert with_ids >= 40, "AMT and EdgeRunner goldens carry model_input_ids"


def test_goldens_of_every_other_registered_scheme_through_the_hooks():
    """Goldens of schemes registered after the five above (deepmesh, silksong, treemeshgpt, meshxl,
    …): picked up by name from the registry, compared through the trait hooks — the reference's
    ids (`tokens`), the loader's `model_input_ids`, `rejected: …` statuses and `ok_over_limit`."""
    root = SHARED / "golden"
    if not root.is_dir():
        print(f"SKIP golden hooks: {root} is absent")
        return
    known = {s for s, _, _ in GOLDEN_SUFFIXES}
    registered = set(meshbench.tokenizers())
    failures, checked = [], 0
    for sub in ["synthetic", "corpus"]:
        for f in sorted((root / sub).glob("*.*.json")):
            stem, scheme = f.name[: -len(".json")].rsplit(".", 1)
            if f".{scheme}.json" in known or scheme.replace("_", "-") not in registered:
                continue
            g = json.loads(f.read_text())
            obj = f.with_name(stem + ".obj")
            status = g.get("status", "ok")
            try:
                enc = meshbench.tokenize(str(obj), tokenizer=scheme.replace("_", "-"), model_input=True)
            except meshbench.MeshbenchError as e:
                if not (status.startswith("rejected") and "rejected" in str(e)):
                    failures.append(f"{f.name}: error {e} but golden status {status}")
                checked += 1
                continue
            checked += 1
            if status.startswith("rejected"):
                failures.append(f"{f.name}: tokenized, but golden status {status}")
                continue
            if enc.reference_ids.tolist() != g["tokens"]:
                failures.append(f"{f.name}: reference ids differ from the golden tokens")
            if "model_input_ids" in g and enc.model_input_ids.tolist() != g["model_input_ids"]:
                failures.append(f"{f.name}: model_input_ids differ")
            if enc.over_limit != (status == "ok_over_limit"):
                failures.append(f"{f.name}: over_limit {enc.over_limit} but golden status {status}")
    assert not failures, "\n".join(failures)
    print(f"golden hooks: {checked} goldens of {sorted(registered)} checked")
