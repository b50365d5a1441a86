"""Cross-check tests: hand-made meshes and the builtin corpus always; the 1,500 shared meshes when
../shared exists. Each test fails on any unexplained disagreement between meshbench and the
reference tools, and the checkers themselves are shown to catch a wrong figure."""

from __future__ import annotations

import copy
import csv
import json
import os
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import SHARED
from meshes import cases


def write_cases(d: Path) -> list[Path]:
    d.mkdir(parents=True, exist_ok=True)
    files = []
    for name, (text, _) in sorted(cases().items()):
        p = d / f"{name}.obj"
        p.write_text(text)
        files.append(p)
    return files


@pytest.fixture(scope="module")
def hand_made(tmp_path_factory, meshbench, cc):
    d = tmp_path_factory.mktemp("hand")
    files = write_cases(d / "meshes")
    compat = cc.meshbench_check(meshbench, files, ["--pymeshlab-compat"], 2)
    default = cc.meshbench_check(meshbench, files, [], 2)
    noweld = cc.meshbench_check(meshbench, files, ["--no-weld"], 2)
    ref, _ = cc.reference_figures(files, 2)
    return d, files, compat, default, noweld, ref


def test_hand_made_meshes_have_the_known_figures_in_every_tool(hand_made):
    _, files, compat, default, noweld, ref = hand_made
    expected = {name: want for name, (_, want) in cases().items()}
    for f in files:
        want, c, n, r = expected[f.stem], compat[str(f)], noweld[str(f)], ref[str(f)]
        assert "reference_error" not in r, r
        for key, pml_key in [("boundary_edges", "pml_boundary_edges"), ("non_manifold_edges", "pml_non_two_manifold_edges"),
                             ("non_manifold_vertices", "pml_non_two_manifold_vertices"), ("components", "pml_connected_components_number"),
                             ("two_manifold", "pml_is_mesh_two_manifold"), ("holes", "pml_number_holes"), ("si", "pml_si_faces")]:
            ours = {"holes": "pymeshlab_holes", "si": "self_intersecting_faces"}.get(key, key)
            if want.get(key) is not None:
                assert c[ours] == want[key], (f.stem, key, c)
                assert r[pml_key] == want[key], (f.stem, pml_key, r)
        if "watertight" in want:
            assert r["tm_watertight"] == want["watertight"], (f.stem, r)
            assert (n["boundary_edges"] == 0 and n["non_manifold_edges"] == 0) == want["watertight"]
        if "m3" in want:
            assert r["m3_no_error"] == want["m3"], (f.stem, r)
            assert n["closed_and_oriented"] == want["m3"], (f.stem, n)


def test_hand_made_special_cases(hand_made):
    _, files, compat, default, noweld, ref = hand_made
    by = {f.stem: str(f) for f in files}
    # PyMeshLab's loader drops the two repeated-index faces; compat mode does too and says so
    assert ref[by["repeated"]]["pml_faces_loaded"] == 12
    assert compat[by["repeated"]]["faces_dropped_repeated_index"] == 2
    assert default[by["repeated"]]["faces"] == 14
    # the soup: PyMeshLab does not weld (36 boundary edges); the default mode welds 28 vertices
    assert ref[by["soup"]]["pml_boundary_edges"] == 36
    assert default[by["soup"]]["vertices_merged"] == 28 and default[by["soup"]]["boundary_edges"] == 0
    # intersecting tilted boxes are found by both; the axis-aligned coplanar overlap by neither
    assert ref[by["boxes"]]["pml_si_faces"] > 0
    assert compat[by["boxes"]]["self_intersecting_faces"] == ref[by["boxes"]]["pml_si_faces"]
    assert ref[by["coplanar"]]["pml_si_faces"] == 0


def test_hand_made_crosscheck_passes_and_explains_the_loader_quirk(hand_made, cc):
    d, files, compat, default, noweld, ref = hand_made
    figs, failures = cc.compare_topology(files, compat, default, noweld, ref)
    assert not failures
    assert sum(f.unexplained for f in figs) == 0, [x for f in figs for x in f.disagreements if not x["explained"]]
    explained = [x for f in figs for x in f.disagreements if x["explained"]]
    # default mode vs PyMeshLab on the repeated-index mesh and the soup: explained, not hidden
    assert any(x["mesh"] == "repeated.obj" and "repeated-index" in x["explanation"] for x in explained)
    assert any(x["mesh"] == "soup.obj" and "welds" in x["explanation"] for x in explained)


def test_weld_pymeshlab_equals_pymeshlab_load_and_merge_on_every_hand_made_mesh(hand_made, meshbench, cc):
    _, files, compat, default, noweld, ref = hand_made
    merged = cc.meshbench_check(meshbench, files, ["--weld", "pymeshlab"], 2)
    figs, failures = cc.compare_topology(files, compat, default, noweld, ref, merged)
    assert not failures
    merge_figs = [f for f in figs if f.name.startswith("merge: ")]
    assert merge_figs and all(f.compared == len(files) for f in merge_figs)
    assert all(f.agreeing == f.compared for f in merge_figs), [x for f in merge_figs for x in f.disagreements]


def test_a_wrong_harness_figure_is_an_unexplained_disagreement(hand_made, cc):
    _, files, compat, default, noweld, ref = hand_made
    bad = copy.deepcopy(compat)
    bad[str(files[0])]["boundary_edges"] += 1
    bad[str(files[1])]["self_intersecting_faces"] += 1
    figs, _ = cc.compare_topology(files, bad, default, noweld, ref)
    by = {f.name: f for f in figs}
    assert by["boundary_edges"].unexplained == 1
    assert by["self_intersecting_faces"].unexplained == 1


def test_pymeshlab_workers_are_fresh_processes(hand_made, cc):
    """Every reference figure must come from the first call in its process (metrics.md §2.8.1):
    repeated runs give identical figures."""
    _, files, *_ , ref = hand_made
    again, _ = cc.reference_figures(files, 2)
    strip = lambda r: {k: v for k, v in r.items() if not k.endswith("_ms")}  # noqa: E731
    assert {k: strip(v) for k, v in again.items()} == {k: strip(v) for k, v in ref.items()}


def test_builtin_corpus(tmp_path, cc):
    out = tmp_path / "report"
    rc = cc.main(["--corpus", "builtin", "--out", str(out), "--jobs", "2", "--seq-limit", "16", "--dist-limit", "10"])
    summary = json.loads((out / "crosscheck.json").read_text())
    assert rc == 0, (out / "crosscheck.md").read_text()
    meshes = summary["facts"]["meshes"]
    assert meshes >= 48
    for f in summary["figures"]:
        if f["section"].startswith("PyMeshLab") or f["section"] in ("trimesh", "manifold3d"):
            assert f["compared"] == meshes, f
    assert (out / "crosscheck.md").read_text().count("| round trip |") == 1
    assert (out / "crosscheck.csv").exists()


# ---- the distance checker against a Python mirror of `eval --dump-samples` -----------------------


def mirror_dump(a: np.ndarray, b: np.ndarray) -> dict:
    """What the harness writes per pair, computed by brute force (no k-d tree)."""
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    ab, ba = d.min(axis=1), d.min(axis=0)
    return {"gt_samples": a.tolist(), "pred_samples": b.tolist(), "cd": ab.mean() + ba.mean(), "hd": max(ab.max(), ba.max()),
            "cd_gt_to_pred": ab.mean(), "cd_pred_to_gt": ba.mean(), "hd_gt_to_pred": ab.max(), "hd_pred_to_gt": ba.max()}


def test_distance_checkers_on_mirror_output(tmp_path, cc):
    import trimesh

    rng = np.random.default_rng(7)
    gt_dir, pred_dir = tmp_path / "gt", tmp_path / "pred"
    gt_dir.mkdir()
    pred_dir.mkdir()
    dumps = tmp_path / "samples" / "noisy"
    dumps.mkdir(parents=True)
    rows = []
    for k in range(4):
        gt = trimesh.creation.icosphere(subdivisions=2)
        pred = gt.copy()
        pred.vertices = pred.vertices + rng.normal(scale=0.02 * (k + 1), size=pred.vertices.shape)
        gt.export(gt_dir / f"m{k}.obj")
        pred.export(pred_dir / f"m{k}.obj")
        # the "harness" side, mirrored in Python: its own draws (seeds the checker never uses)
        g = trimesh.Trimesh(cc.normalise(np.asarray(gt.vertices)), gt.faces, process=False)
        p = trimesh.Trimesh(cc.normalise(np.asarray(pred.vertices)), pred.faces, process=False)
        runs = []
        for s in range(20):
            a, _ = trimesh.sample.sample_surface(g, 1024, seed=10_000 + 100 * k + 2 * s)
            b, _ = trimesh.sample.sample_surface(p, 1024, seed=10_001 + 100 * k + 2 * s)
            d = mirror_dump(np.asarray(a), np.asarray(b))
            if s == 0:
                (dumps / f"m{k}.json").write_text(json.dumps({**d, "normalization": "LongestSide(1.9)", "samples": 1024}))
            runs.append((d["cd"], d["hd"]))
        runs = np.array(runs)
        rows.append({"method": "noisy", "stem": f"m{k}", "status": "ok", "gt_kind": "mesh", "cd": runs[:, 0].mean(), "hd": runs[:, 1].mean(),
                     "cd_std": runs[:, 0].std(ddof=1), "hd_std": runs[:, 1].std(ddof=1)})

    def write_rows(rows):
        with open(tmp_path / "rows.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)

    write_rows(rows)
    mesh_for = lambda method, stem: (gt_dir / f"{stem}.obj", pred_dir / f"{stem}.obj")  # noqa: E731
    figs, facts = cc.check_distance_dumps(tmp_path / "samples")
    sfigs, sfacts = cc.check_seeded_means(tmp_path / "rows.csv", mesh_for, 20, 1024, cc.half_from_normalization("LongestSide(1.9)"))
    assert facts["dumps"] == 4 and sfacts["seeded_pairs"] == 4
    assert all(f.compared == 4 and f.unexplained == 0 for f in figs + sfigs), [(f.name, f.compared, f.disagreements) for f in figs + sfigs if f.compared != 4 or f.unexplained]
    # a CD 0.1 % off is caught on the same points; a 5 % bias of the seeded mean is caught too
    d = json.loads((dumps / "m0.json").read_text())
    d["cd"] *= 1.001
    (dumps / "m0.json").write_text(json.dumps(d))
    rows[1]["cd"] *= 1.05
    write_rows(rows)
    figs, _ = cc.check_distance_dumps(tmp_path / "samples")
    sfigs, _ = cc.check_seeded_means(tmp_path / "rows.csv", mesh_for, 20, 1024, 0.95)
    by = {f.name: f for f in figs + sfigs}
    assert by["cd (same points)"].unexplained == 1
    assert by["cd mean of 20 seeds (trimesh)"].unexplained == 1
    assert by["hd mean of 20 seeds (trimesh)"].unexplained == 0


# ---- the sequence checker on real token dumps ----------------------------------------------------


def test_token_dump_checker_catches_a_broken_round_trip(tmp_path, meshbench, cc):
    files = write_cases(tmp_path / "meshes")
    cube = [f for f in files if f.stem == "boxes"]
    out = tmp_path / "tokens"
    names = cc.make_token_dumps(meshbench, cube, out, 2)
    assert "nautilus" in names
    total = 0
    for d in sorted(out.iterdir()):
        figs, facts = cc.check_token_dumps(d)
        total += facts["token_dumps"]
        assert all(f.unexplained == 0 for f in figs), [f.disagreements for f in figs]
    assert total == 2 * len(names)
    victim = next((out / "nautilus.reference").glob("*.json"))
    d = json.loads(victim.read_text())
    d["decoded_mesh"]["faces"] = d["decoded_mesh"]["faces"][:-1]
    victim.write_text(json.dumps(d))
    figs, _ = cc.check_token_dumps(out / "nautilus.reference")
    by = {f.name: f for f in figs}
    assert by["round trip"].unexplained == 1
    assert by["decoded faces"].unexplained == 1
    assert by["compression ratio"].unexplained == 1


# ---- the shared corpus ---------------------------------------------------------------------------


def test_shared_corpus(tmp_path, cc):
    corpus = SHARED / "corpus"
    if not (corpus / "obj").is_dir():
        if os.environ.get("MESHBENCH_REQUIRE_SHARED", "0") not in ("", "0"):
            pytest.fail(f"{corpus} not found and MESHBENCH_REQUIRE_SHARED is set")
        pytest.skip(f"{corpus} not found: the 1,500-mesh cross-check needs ../shared (CI has it)")
    out = tmp_path / "report"
    t0 = time.perf_counter()
    rc = cc.main(["--corpus", str(corpus), "--out", str(out), "--jobs", "2", "--seq-limit", "30", "--dist-limit", "30"])
    summary = json.loads((out / "crosscheck.json").read_text())
    print(f"shared corpus cross-check: {summary['facts']['meshes']} meshes in {time.perf_counter() - t0:.1f} s")
    assert rc == 0, (out / "crosscheck.md").read_text()[:5000]
    assert summary["facts"]["meshes"] == 1500
