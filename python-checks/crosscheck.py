#!/usr/bin/env python3
"""Cross-check meshbench's per-mesh figures against PyMeshLab, trimesh, manifold3d, scipy and numpy.

    python python-checks/crosscheck.py --corpus DIR|builtin --out reports/crosscheck/ \
        [--meshbench PATH] [--limit N] [--jobs N] [--seq-limit N] [--dist-limit N]

What is compared, per mesh (definitions: ../shared/reference/metrics.md §2; the conversions are
spelled out in the report, see FIGURE_NOTES):

* PyMeshLab ``get_topological_measures`` on the OBJ file, against ``meshbench check
  --pymeshlab-compat`` (its OBJ loader drops faces repeating a vertex index and does not weld; the
  compat mode does the same). Exact equality. The default (welding) mode is compared too; where it
  differs only because the loader dropped faces, that is the documented quirk.
* PyMeshLab ``compute_selection_by_self_intersections_per_face`` against ``--si-mode meshlab``:
  exact equality of the selected-face count.
* trimesh (``process=False``: no merge, the file's own indexing) against ``meshbench check
  --no-weld``: watertight, boundary and non-manifold edge counts.
* manifold3d ``Manifold(Mesh64(...)).status() == NoError`` against ``closed_and_oriented``
  (``--no-weld``); manifold3d collapses degenerate triangles, so its triangle count is compared too.
* distances: ``meshbench eval --dump-samples`` points, CD/HD recomputed with scipy's cKDTree
  (relative 1e-6) and an independent trimesh sampling over 20 seeds (within the seed spread).
* sequences: ``meshbench tokenize --out`` dumps; round trip and tokens / (9 N) recomputed with numpy.

Every PyMeshLab figure comes from a fresh process: workers are forked from this process after the
import and before any filter ran, one per (mesh, filter) (metrics.md §2.8.1: vcglib leaks flag bits
across calls, so only the first call in a process is trustworthy).

Exit status: 0 when every disagreement is explained by a documented quirk, 1 otherwise, 2 on bad usage.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import multiprocessing as mp
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# Imported here, in the parent, so that forked workers start with the libraries loaded but with
# no PyMeshLab filter ever run (the state §2.8.1 requires).
import pymeshlab  # noqa: E402
import trimesh  # noqa: E402
import manifold3d  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
MESH_EXTENSIONS = (".obj", ".ply", ".stl", ".off")
TOKENIZER_DUMP_FORMAT = "meshbench-token-dump/1"


# --------------------------------------------------------------------------------------------------
# finding the binary and the meshes


def find_meshbench(explicit: str | None = None) -> Path:
    """The meshbench binary: explicit path, $MESHBENCH_BIN, $CARGO_TARGET_DIR/release, ~/.cache."""
    candidates = []
    if explicit:
        candidates.append(Path(explicit))
    if os.environ.get("MESHBENCH_BIN"):
        candidates.append(Path(os.environ["MESHBENCH_BIN"]))
    if os.environ.get("CARGO_TARGET_DIR"):
        candidates.append(Path(os.environ["CARGO_TARGET_DIR"]) / "release" / "meshbench")
    candidates.append(Path("/root/.cache/meshbench/target/release/meshbench"))
    candidates.append(Path.home() / ".cache" / "meshbench" / "target" / "release" / "meshbench")
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    raise SystemExit(
        "meshbench binary not found (tried: " + ", ".join(map(str, candidates)) + "); build it with "
        "`cargo build --release -p harness` or pass --meshbench / set MESHBENCH_BIN"
    )


def list_meshes(corpus: str, meshbench: Path, workdir: Path) -> list[Path]:
    """Mesh files of a corpus: `builtin` (written by `meshbench corpus builtin`), a directory (its
    `obj/` folder if it has one, as ../shared/corpus does), sorted by name."""
    if corpus == "builtin":
        out = workdir / "builtin"
        run([str(meshbench), "corpus", "builtin", "--out", str(out)])
        root = out
    else:
        root = Path(corpus)
        if not root.is_dir():
            raise SystemExit(f"--corpus {corpus}: not a directory (nor `builtin`)")
        if (root / "obj").is_dir():
            root = root / "obj"
    files = sorted(p for p in root.iterdir() if p.suffix.lower() in MESH_EXTENSIONS and p.is_file())
    if not files:
        raise SystemExit(f"no mesh files in {root}")
    return files


def run(cmd: list[str], ok_codes=(0,), **kw) -> subprocess.CompletedProcess:
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if p.returncode not in ok_codes:
        raise SystemExit(f"command failed ({p.returncode}): {' '.join(cmd[:6])} ...\n{p.stderr[-2000:]}")
    return p


def meshbench_check(meshbench: Path, files: list[Path], flags: list[str], jobs: int) -> dict[str, dict]:
    """`meshbench check --json FLAGS FILES` (one batch; exit 1 = some files failed, still parsed)."""
    cmd = [str(meshbench), "--threads", str(jobs), "check", "--json", *flags, *map(str, files)]
    p = run(cmd, ok_codes=(0, 1))
    records = [json.loads(line) for line in p.stdout.splitlines() if line.strip()]
    if len(records) != len(files):
        raise SystemExit(f"meshbench check returned {len(records)} records for {len(files)} files")
    return {str(f): r for f, r in zip(files, records)}


# --------------------------------------------------------------------------------------------------
# reference tools, one fresh (forked) process per PyMeshLab call


def _pymeshlab_topology(path: str) -> dict:
    t0 = time.perf_counter()
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(path)
    m = ms.current_mesh()
    loaded = {"pml_faces_loaded": m.face_number(), "pml_vertices_loaded": m.vertex_number()}
    t1 = time.perf_counter()
    topo = ms.get_topological_measures()
    t2 = time.perf_counter()
    return {**loaded, **{f"pml_{k}": v for k, v in topo.items()}, "pml_topo_ms": (t2 - t1) * 1e3, "pml_load_ms": (t1 - t0) * 1e3}


def _pymeshlab_self_intersections(path: str) -> dict:
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(path)
    t1 = time.perf_counter()
    ms.compute_selection_by_self_intersections_per_face()
    t2 = time.perf_counter()
    return {"pml_si_faces": ms.current_mesh().selected_face_number(), "pml_si_ms": (t2 - t1) * 1e3}


def halfedges_paired(faces: np.ndarray) -> bool:
    """manifold3d's topological test (numpy): every undirected edge is traversed as often in one
    direction as in the other, so its half-edges pair up. Unlike "exactly two faces per edge" this
    accepts an edge with four faces, two each way."""
    if len(faces) == 0:
        return False
    a, b = faces.reshape(-1), np.roll(faces, -1, axis=1).reshape(-1)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    _, inv = np.unique(np.stack([lo, hi], axis=1), axis=0, return_inverse=True)
    balance = np.zeros(inv.max() + 1, dtype=np.int64)
    np.add.at(balance, inv.reshape(-1), np.where(a < b, 1, -1))
    return bool((balance == 0).all())


def _trimesh_manifold(path: str) -> dict:
    mesh = trimesh.load(path, process=False, force="mesh")
    faces = np.asarray(mesh.faces, dtype=np.int64)
    out = {"tm_faces": int(len(faces)), "tm_vertices": int(len(mesh.vertices))}
    if len(faces):
        _, counts = np.unique(np.sort(mesh.edges, axis=1), axis=0, return_counts=True)
    else:
        counts = np.zeros(0, dtype=np.int64)
    out["tm_boundary_edges"] = int((counts == 1).sum())
    out["tm_non_manifold_edges"] = int((counts > 2).sum())
    out["tm_watertight"] = bool(mesh.is_watertight)
    out["halfedges_paired"] = halfedges_paired(faces)
    # manifold3d in double precision (Mesh64), as the harness works in f64: a float32 copy could
    # merge nothing (topology is by index) but would move the degenerate-triangle collapse.
    m = manifold3d.Mesh64(
        vert_properties=np.asarray(mesh.vertices, dtype=np.float64),
        tri_verts=faces.astype(np.uint64) if len(faces) else np.zeros((0, 3), np.uint64),
    )
    man = manifold3d.Manifold(m)
    out["m3_status"] = str(man.status()).split(".")[-1]
    out["m3_no_error"] = man.status() == manifold3d.Error.NoError
    out["m3_triangles"] = int(man.num_tri())
    return out


def _pymeshlab_merge(path: str) -> dict:
    """Fresh-process PyMeshLab load + `meshing_merge_close_vertices` at its default threshold, then
    the topological measures: the reference of `meshbench check --weld pymeshlab`."""
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(path)
    ms.meshing_merge_close_vertices()
    m = ms.current_mesh()
    topo = ms.get_topological_measures()
    return {"pmm_faces": m.face_number(), "pmm_vertices": m.vertex_number(), **{f"pmm_{k}": v for k, v in topo.items()}}


TASKS = {"topo": _pymeshlab_topology, "si": _pymeshlab_self_intersections, "merge": _pymeshlab_merge, "tm": _trimesh_manifold}


def _run_task(task: tuple[str, str]) -> tuple[str, str, dict]:
    kind, path = task
    try:
        return kind, path, TASKS[kind](path)
    except Exception as e:  # a reference tool failing on one mesh is reported, not fatal
        return kind, path, {"error": f"{type(e).__name__}: {e}"}


def reference_figures(files: list[Path], jobs: int) -> tuple[dict[str, dict], dict]:
    """Runs every reference task. PyMeshLab tasks (topology, self-intersections) each get their own
    forked worker (maxtasksperchild=1): a fork costs ~8 ms here, cheap next to trusting a leaked
    flag bit. trimesh/manifold3d keep no such state and run in reused workers.
    Returns per-file merged dicts and timing facts."""
    ctx = mp.get_context("fork")
    out: dict[str, dict] = {str(f): {} for f in files}
    errors: dict[str, list[str]] = {}
    facts = {}
    for label, kinds, per_child in (("pymeshlab", ("topo", "si", "merge"), 1), ("trimesh_manifold3d", ("tm",), None)):
        tasks = [(k, str(f)) for f in files for k in kinds]
        t0 = time.perf_counter()
        with ctx.Pool(processes=jobs, maxtasksperchild=per_child) as pool:
            for kind, path, res in pool.imap(_run_task, tasks, chunksize=1 if per_child else 4):
                if "error" in res:
                    errors.setdefault(path, []).append(f"{kind}: {res['error']}")
                else:
                    out[path].update(res)
        facts[f"{label}_tasks"] = len(tasks)
        facts[f"{label}_wall_s"] = time.perf_counter() - t0
    for path, errs in errors.items():
        out[path]["reference_error"] = "; ".join(errs)
    facts["workers"] = jobs
    return out, facts


# --------------------------------------------------------------------------------------------------
# comparisons


@dataclass
class Figure:
    """One compared figure: counts and the disagreements."""

    name: str
    tool: str
    harness: str
    compared: int = 0
    agreeing: int = 0
    largest_difference: float = 0.0
    disagreements: list[dict] = field(default_factory=list)

    def add(self, mesh: str, ours, theirs, explain=None, tol_rel: float | None = None) -> None:
        self.compared += 1
        if tol_rel is None:
            diff = abs(float(ours) - float(theirs)) if not isinstance(ours, bool) else float(ours != theirs)
            equal = ours == theirs
        else:
            diff = abs(float(ours) - float(theirs)) / max(abs(float(theirs)), 1e-300)
            equal = diff <= tol_rel
        self.largest_difference = max(self.largest_difference, diff)
        if equal:
            self.agreeing += 1
            return
        why = explain() if explain else None
        self.disagreements.append({"mesh": mesh, "figure": self.name, "meshbench": ours, "reference": theirs, "explained": why is not None, "explanation": why or ""})

    @property
    def unexplained(self) -> int:
        return sum(1 for d in self.disagreements if not d["explained"])


FIGURE_NOTES = {
    "pymeshlab": (
        "PyMeshLab loads the OBJ file itself. Its loader keeps vertices as stored (no weld) and silently drops "
        "faces that repeat a vertex index (`f 3 3 7`, metrics.md §2.8.2), so the reference run of meshbench is "
        "`check --pymeshlab-compat` (same drop, no weld; it reports `faces_dropped_repeated_index`). Definitions "
        "compared one to one: `boundary_edges` = edges with one face; `non_two_manifold_edges` counts each edge "
        "with more than two faces **once** (vcglib `CountEdgeNum`; a fin of 3 faces on one edge is 1, not 3 "
        "incidences — meshbench's `non_manifold_edges` is the same count, PyMeshLab's incidence figure "
        "`incident_faces_on_non_two_manifold_edges` is not compared); `non_two_manifold_vertices` = pinched "
        "vertices not on a non-manifold edge; `connected_components_number` = faces connected through shared "
        "edges (meshbench `components`, not `components_vertex`); `number_holes` and `genus` are −1 on "
        "non-two-manifold meshes in PyMeshLab (meshbench `pymeshlab_holes`, `genus` null → −1)."
    ),
    "trimesh": (
        "trimesh loads with `process=False` (no vertex merge, file indexing), so it is compared with "
        "`check --no-weld`. `watertight` = every edge has exactly two faces = `boundary_edges == 0 and "
        "non_manifold_edges == 0`; boundary / non-manifold edges = unique sorted edges used once / more than twice."
    ),
    "manifold3d": (
        "`Manifold(Mesh64(V, F)).status() == NoError` against `closed_and_oriented` of `check --no-weld` (every "
        "edge has two faces traversed in opposite directions). manifold3d also collapses degenerate triangles "
        "(its triangle count drops, possibly to 0 on double-sided meshes: `NoError` on an empty result) and "
        "accepts pinched vertices (metrics.md §2.8.3); and it pairs half-edges, so an edge with four faces, two in each "
        "direction, passes its test while `closed_and_oriented` (exactly two faces per edge) fails. A disagreement is "
        "explained only when one of these is verified on that mesh (triangle count changed or 0; numpy finds every "
        "edge's half-edges balanced)."
    ),
}


def compare_topology(files, compat, default, noweld, ref, merged=None) -> list[Figure]:
    """`merged` (`check --weld pymeshlab`) is compared with PyMeshLab load + merge when given."""
    figs = {
        "merge: faces": Figure("merge: faces", "PyMeshLab load + merge_close_vertices", "--weld pymeshlab faces"),
        "merge: vertices": Figure("merge: vertices", "PyMeshLab load + merge_close_vertices", "--weld pymeshlab vertices_after_weld"),
        "merge: boundary_edges": Figure("merge: boundary_edges", "PyMeshLab load + merge_close_vertices", "--weld pymeshlab"),
        "merge: non_two_manifold_edges": Figure("merge: non_two_manifold_edges", "PyMeshLab load + merge_close_vertices", "--weld pymeshlab"),
        "merge: non_two_manifold_vertices": Figure("merge: non_two_manifold_vertices", "PyMeshLab load + merge_close_vertices", "--weld pymeshlab"),
        "merge: connected_components_number": Figure("merge: connected_components_number", "PyMeshLab load + merge_close_vertices", "--weld pymeshlab"),
        "merge: is_mesh_two_manifold": Figure("merge: is_mesh_two_manifold", "PyMeshLab load + merge_close_vertices", "--weld pymeshlab"),
        "faces (after load)": Figure("faces (after load)", "PyMeshLab", "compat faces"),
        "boundary_edges": Figure("boundary_edges", "PyMeshLab", "compat boundary_edges"),
        "non_two_manifold_edges": Figure("non_two_manifold_edges", "PyMeshLab", "compat non_manifold_edges"),
        "non_two_manifold_vertices": Figure("non_two_manifold_vertices", "PyMeshLab", "compat non_manifold_vertices"),
        "connected_components_number": Figure("connected_components_number", "PyMeshLab", "compat components"),
        "is_mesh_two_manifold": Figure("is_mesh_two_manifold", "PyMeshLab", "compat two_manifold"),
        "number_holes": Figure("number_holes", "PyMeshLab", "compat pymeshlab_holes"),
        "genus": Figure("genus", "PyMeshLab", "compat genus (null = -1)"),
        "self_intersecting_faces": Figure("self_intersecting_faces", "PyMeshLab", "compat --si-mode meshlab"),
        "default: boundary_edges": Figure("default: boundary_edges", "PyMeshLab", "default (weld, keep all faces)"),
        "default: non_two_manifold_edges": Figure("default: non_two_manifold_edges", "PyMeshLab", "default"),
        "default: non_two_manifold_vertices": Figure("default: non_two_manifold_vertices", "PyMeshLab", "default"),
        "default: connected_components_number": Figure("default: connected_components_number", "PyMeshLab", "default"),
        "default: is_mesh_two_manifold": Figure("default: is_mesh_two_manifold", "PyMeshLab", "default"),
        "default: self_intersecting_faces": Figure("default: self_intersecting_faces", "PyMeshLab", "default --si-mode meshlab"),
        "watertight": Figure("watertight", "trimesh", "no-weld boundary_edges == 0 and non_manifold_edges == 0"),
        "trimesh boundary_edges": Figure("trimesh boundary_edges", "trimesh", "no-weld boundary_edges"),
        "trimesh non_manifold_edges": Figure("trimesh non_manifold_edges", "trimesh", "no-weld non_manifold_edges"),
        "trimesh faces": Figure("trimesh faces", "trimesh", "no-weld faces"),
        "manifold3d NoError": Figure("manifold3d NoError", "manifold3d", "no-weld closed_and_oriented"),
    }
    failures = []
    for f in files:
        key = str(f)
        c, d, n, r = compat[key], default[key], noweld[key], ref[key]
        name = f.name
        if c["status"] != "ok" or "reference_error" in r:
            failures.append({"mesh": name, "meshbench": c["status"], "reference": r.get("reference_error", "")})
            continue
        dropped = c["faces_dropped_repeated_index"]

        def quirk_drop(dropped=dropped, d=d):
            if dropped > 0:
                return (f"PyMeshLab's OBJ loader dropped {dropped} repeated-index face(s) (metrics.md §2.8.2); "
                        "`--pymeshlab-compat` matches")
            if d["vertices_merged"] > 0:
                return f"the default mode welds {d['vertices_merged']} vertices, PyMeshLab does not; `--pymeshlab-compat` matches"
            return None

        w = merged[key] if merged is not None else {"status": "not run"}
        if w["status"] == "ok" and "pmm_faces" in r:
            # No explanation is accepted: `--weld pymeshlab` must equal PyMeshLab on every mesh.
            for fig, ours, theirs in [
                ("faces", w["faces"], r["pmm_faces"]),
                ("vertices", w["vertices_after_weld"], r["pmm_vertices"]),
                ("boundary_edges", w["boundary_edges"], r["pmm_boundary_edges"]),
                ("non_two_manifold_edges", w["non_manifold_edges"], r["pmm_non_two_manifold_edges"]),
                ("non_two_manifold_vertices", w["non_manifold_vertices"], r["pmm_non_two_manifold_vertices"]),
                ("connected_components_number", w["components"], r["pmm_connected_components_number"]),
                ("is_mesh_two_manifold", w["two_manifold"], bool(r["pmm_is_mesh_two_manifold"])),
            ]:
                figs["merge: " + fig].add(name, ours, theirs)
        figs["faces (after load)"].add(name, c["faces"], r["pml_faces_loaded"])
        figs["boundary_edges"].add(name, c["boundary_edges"], r["pml_boundary_edges"])
        figs["non_two_manifold_edges"].add(name, c["non_manifold_edges"], r["pml_non_two_manifold_edges"])
        figs["non_two_manifold_vertices"].add(name, c["non_manifold_vertices"], r["pml_non_two_manifold_vertices"])
        figs["connected_components_number"].add(name, c["components"], r["pml_connected_components_number"])
        figs["is_mesh_two_manifold"].add(name, c["two_manifold"], bool(r["pml_is_mesh_two_manifold"]))
        figs["number_holes"].add(name, c["pymeshlab_holes"], r["pml_number_holes"])
        figs["genus"].add(name, -1 if c["genus"] is None else c["genus"], r["pml_genus"])
        figs["self_intersecting_faces"].add(name, c["self_intersecting_faces"], r["pml_si_faces"])
        for fig, ours, theirs in [
            ("boundary_edges", d["boundary_edges"], r["pml_boundary_edges"]),
            ("non_two_manifold_edges", d["non_manifold_edges"], r["pml_non_two_manifold_edges"]),
            ("non_two_manifold_vertices", d["non_manifold_vertices"], r["pml_non_two_manifold_vertices"]),
            ("connected_components_number", d["components"], r["pml_connected_components_number"]),
            ("is_mesh_two_manifold", d["two_manifold"], bool(r["pml_is_mesh_two_manifold"])),
            ("self_intersecting_faces", d["self_intersecting_faces"], r["pml_si_faces"]),
        ]:
            figs["default: " + fig].add(name, ours, theirs, quirk_drop)

        figs["trimesh faces"].add(name, n["faces"], r["tm_faces"])
        figs["watertight"].add(name, n["boundary_edges"] == 0 and n["non_manifold_edges"] == 0, r["tm_watertight"])
        figs["trimesh boundary_edges"].add(name, n["boundary_edges"], r["tm_boundary_edges"])
        figs["trimesh non_manifold_edges"].add(name, n["non_manifold_edges"], r["tm_non_manifold_edges"])

        def quirk_m3(n=n, r=r):
            if r["m3_no_error"] and r["m3_triangles"] == 0:
                return (f"manifold3d says NoError but kept 0 of {n['faces']} triangles (empty result; metrics.md §2.8.3)")
            if r["m3_no_error"] and r["halfedges_paired"] and n["non_manifold_edges"] > 0 and n["boundary_edges"] == 0:
                return (f"definitional: manifold3d pairs half-edges, so its {n['non_manifold_edges']} edge(s) with > 2 faces "
                        "(as many each way, checked with numpy) pass; closed_and_oriented requires exactly 2 faces per edge")
            if r["m3_triangles"] != n["faces"]:
                return (f"manifold3d collapsed triangles ({n['faces']} → {r['m3_triangles']}; {n['degenerate_faces']} "
                        "degenerate in the input; metrics.md §2.8.3)")
            return None

        figs["manifold3d NoError"].add(name, n["closed_and_oriented"], r["m3_no_error"], quirk_m3)
    return list(figs.values()), failures


# --------------------------------------------------------------------------------------------------
# distances (eval --dump-samples)


def directed(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from each point of a to its nearest point of b (scipy cKDTree, exact)."""
    d, _ = cKDTree(b).query(a, k=1)
    return d


def cd_hd(a: np.ndarray, b: np.ndarray) -> dict:
    ab, ba = directed(a, b), directed(b, a)
    return {"cd_ab": ab.mean(), "cd_ba": ba.mean(), "cd": ab.mean() + ba.mean(), "hd_ab": ab.max(), "hd_ba": ba.max(), "hd": max(ab.max(), ba.max())}


def normalise(v: np.ndarray, half: float = 0.95) -> np.ndarray:
    """AABB centre to the origin, longest side to 2·half (metrics.md §1, the harness default)."""
    lo, hi = v.min(axis=0), v.max(axis=0)
    return (v - (lo + hi) / 2) * (2 * half / max((hi - lo).max(), 1e-300))


def seeded_cd_hd(gt: trimesh.Trimesh, pred: trimesh.Trimesh, n: int, seeds: int, half: float | None) -> np.ndarray:
    """CD, HD of trimesh samples (seeds 0..seeds-1) of the two normalised meshes: array (seeds, 2)."""
    norm = (lambda v: v) if half is None else (lambda v: normalise(v, half))
    g = trimesh.Trimesh(norm(np.asarray(gt.vertices, dtype=np.float64)), gt.faces, process=False)
    p = trimesh.Trimesh(norm(np.asarray(pred.vertices, dtype=np.float64)), pred.faces, process=False)
    out = []
    for s in range(seeds):
        a, _ = trimesh.sample.sample_surface(g, n, seed=2 * s)
        b, _ = trimesh.sample.sample_surface(p, n, seed=2 * s + 1)
        r = cd_hd(np.asarray(a), np.asarray(b))
        out.append((r["cd"], r["hd"]))
    return np.array(out)


def half_from_normalization(text: str) -> float | None:
    """`LongestSide(1.9)` → 0.95 (half the side); `None` → no normalisation."""
    if text.startswith("LongestSide(") and text.endswith(")"):
        return float(text[len("LongestSide("):-1]) / 2
    if text == "None":
        return None
    raise ValueError(f"unknown normalization {text!r} in a sample dump")


def check_distance_dumps(dump_dir: Path, limit: int | None = None) -> tuple[list[Figure], dict]:
    """Every `dump_dir/<method>/<stem>.json` (`eval --dump-samples`): CD, HD and the four directed
    figures recomputed with cKDTree from exactly the dumped points (relative tolerance 1e-6)."""
    # dump key → key of cd_hd() (a = ground truth, b = prediction)
    keys = {"cd": "cd", "hd": "hd", "cd_gt_to_pred": "cd_ab", "cd_pred_to_gt": "cd_ba", "hd_gt_to_pred": "hd_ab", "hd_pred_to_gt": "hd_ba"}
    exact = {k: Figure(f"{k} (same points)", "scipy cKDTree", f"eval {k}") for k in keys}
    dumps = sorted(dump_dir.glob("*/*.json"))
    if limit:
        dumps = dumps[:limit]
    samples = set()
    for path in dumps:
        d = json.loads(path.read_text())
        label = f"{path.parent.name}/{path.stem}"
        a = np.asarray(d["gt_samples"], dtype=np.float64)
        b = np.asarray(d["pred_samples"], dtype=np.float64)
        samples.add((len(a), len(b)))
        ours = cd_hd(a, b)
        for k, fig in exact.items():
            fig.add(label, d[k], ours[keys[k]], tol_rel=1e-6)
    return list(exact.values()), {"dumps": len(dumps), "sample_counts": sorted(samples)}


def check_seeded_means(rows_csv: Path, mesh_for, seeds: int, samples: int, half: float | None, z_max: float = 5.0) -> tuple[list[Figure], dict]:
    """`eval --repeats seeds` rows (mean and std of CD/HD over the harness's seeds) against the mean
    and std over `seeds` independent trimesh samplings of the same two meshes, normalised the same
    way. Agreement: |mean_h − mean_t| ≤ z_max · sqrt((std_h² + std_t²) / seeds), i.e. the two means
    are within z_max standard errors; the largest difference is reported in standard errors."""
    figs = {k: Figure(f"{k} mean of {seeds} seeds (trimesh)", f"trimesh sample_surface + cKDTree, {seeds} seeds", f"eval --repeats {seeds} {k}") for k in ("cd", "hd")}
    spreads = {"cd": [], "hd": []}
    signed = {"cd": [], "hd": []}
    with open(rows_csv, newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["status"] == "ok" and r["gt_kind"] == "mesh"]
    for r in rows:
        pair = mesh_for(r["method"], r["stem"])
        if pair is None:
            continue
        gt = trimesh.load(pair[0], process=False, force="mesh")
        pred = trimesh.load(pair[1], process=False, force="mesh")
        runs = seeded_cd_hd(gt, pred, samples, seeds, half)
        label = f"{r['method']}/{r['stem']}"
        for j, k in enumerate(("cd", "hd")):
            mt, st = runs[:, j].mean(), runs[:, j].std(ddof=1)
            mh, sh = float(r[k]), float(r[f"{k}_std"])
            spreads[k].append(st / max(mt, 1e-300))
            se = math.sqrt((sh * sh + st * st) / seeds)
            signed[k].append((r["stem"], (mh - mt) / max(se, 1e-300)))
            z = abs(mh - mt) / max(se, 1e-300)
            fig = figs[k]
            fig.compared += 1
            fig.largest_difference = max(fig.largest_difference, z)
            if z <= z_max or abs(mh - mt) <= 1e-9:
                fig.agreeing += 1
            else:
                fig.disagreements.append({"mesh": label, "figure": fig.name, "meshbench": f"{mh:.6g} ± {sh:.3g}", "reference": f"{mt:.6g} ± {st:.3g}", "explained": False, "explanation": ""})
    # A bias shared by all pairs moves the mean signed difference (in standard errors) away from 0.
    # Pairs of one ground truth share its samples (harness and trimesh alike), so the mean is taken
    # per stem first and its standard error over stems.
    bias = {}
    for k, v in signed.items():
        per_stem: dict[str, list[float]] = {}
        for stem, z in v:
            per_stem.setdefault(stem, []).append(z)
        m = np.array([np.mean(zs) for zs in per_stem.values()])
        if len(m) > 1:
            bias[k] = {"mean_z": round(float(m.mean()), 3), "se_over_stems": round(float(m.std(ddof=1) / math.sqrt(len(m))), 3), "stems": len(m)}
    return list(figs.values()), {"seeded_pairs": len(rows), "seed_spread_median_rel": {k: float(np.median(v)) if v else None for k, v in spreads.items()}, "signed_z_bias": bias}


# --------------------------------------------------------------------------------------------------
# sequences (tokenize --out dumps)


def _lex_less(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise lexicographic a < b for two (F, k) integer arrays."""
    diff = a != b
    first = diff.argmax(axis=1)
    rows = np.arange(len(a))
    return diff.any(axis=1) & (a[rows, first] < b[rows, first])


def canonical_faces(vertices: np.ndarray, faces: np.ndarray, keeps_orientation: bool) -> np.ndarray:
    """Faces as rows of 9 corner coordinates, canonical per face (smallest rotation if the
    orientation is kept, sorted corners otherwise), rows sorted: equal arrays = equal multisets."""
    if len(faces) == 0:
        return np.zeros((0, 9), dtype=np.int64)
    tri = np.asarray(vertices, dtype=np.int64)[np.asarray(faces, dtype=np.int64)]  # (F, 3, 3)
    if keeps_orientation:
        best = tri.reshape(len(tri), 9)
        for k in (1, 2):
            rot = np.roll(tri, -k, axis=1).reshape(len(tri), 9)
            best = np.where(_lex_less(rot, best)[:, None], rot, best)
        rows = best
    else:
        idx = np.lexsort((tri[:, :, 2], tri[:, :, 1], tri[:, :, 0]), axis=1)
        rows = np.take_along_axis(tri, idx[:, :, None], axis=1).reshape(len(tri), 9)
    return rows[np.lexsort(rows.T[::-1])]


def edge_set(m: dict) -> set:
    """Undirected edges of a grid mesh, as pairs of vertex coordinates (so vertex ids do not matter)."""
    v = [tuple(p) for p in np.asarray(m["vertices"]).reshape(-1, 3).tolist()]
    out = set()
    for f in np.asarray(m["faces"]).reshape(-1, 3).tolist():
        for i in range(3):
            a, b = v[f[i]], v[f[(i + 1) % 3]]
            if a != b:
                out.add((min(a, b), max(a, b)))
    return out


def check_token_dumps(dump_dir: Path) -> tuple[list[Figure], dict]:
    """Round trip and compression ratio of every `*.json` token dump, recomputed with numpy."""
    rt = Figure("round trip", "numpy (decoded vs encoded face multiset)", "tokenize dump round_trip")
    cr = Figure("compression ratio", "numpy tokens / (9 N), N = decoded faces", "tokenize dump compression_ratio")
    nd = Figure("decoded faces", "numpy len(decoded_mesh.faces)", "tokenize dump decoded_faces")
    per_tok: dict[str, list[int]] = {}
    dumps = sorted(dump_dir.glob("*.json"))
    for path in dumps:
        d = json.loads(path.read_text())
        if d.get("format") != TOKENIZER_DUMP_FORMAT:
            raise SystemExit(f"{path}: unknown token dump format {d.get('format')!r}")
        label = f"{d['tokenizer']}/{d['protocol']}/{Path(d['mesh']).stem}"
        enc, dec = d["encoded_mesh"], d["decoded_mesh"]
        a = canonical_faces(np.asarray(enc["vertices"]).reshape(-1, 3), np.asarray(enc["faces"]).reshape(-1, 3), d["keeps_orientation"])
        b = canonical_faces(np.asarray(dec["vertices"]).reshape(-1, 3), np.asarray(dec["faces"]).reshape(-1, 3), d["keeps_orientation"])
        same = a.shape == b.shape and bool((a == b).all())
        lossy = bool(d.get("lossy_faces", False))
        # A lossy reference decoder (Silksong) is judged on the edge graph the tokens encode, and
        # its ratio is over the encoded faces (the decoder may recover fewer).
        rt.add(label, bool(d["round_trip"]), edge_set(enc) == edge_set(dec) if lossy else same)
        n_dec = len(dec["faces"])
        nd.add(label, d["decoded_faces"], n_dec)
        tokens = np.asarray(d["tokens"], dtype=np.int64)
        n_ratio = len(enc["faces"]) if lossy else n_dec
        if n_ratio > 0 and d["compression_ratio"] is not None:
            cr.add(label, d["compression_ratio"], len(tokens) / (9.0 * n_ratio), tol_rel=1e-12)
        s = per_tok.setdefault(f"{d['tokenizer']} ({d['protocol']})", [0, 0, 0])
        s[0] += 1
        s[1] += int(same)
        s[2] += len(tokens)
    return [rt, nd, cr], {"token_dumps": len(dumps), "per_tokenizer": per_tok}


def tokenizer_names(meshbench: Path) -> list[str]:
    p = subprocess.run([str(meshbench), "tokenize", "--tokenizer", "?", "/dev/null"], capture_output=True, text=True)
    text = p.stderr + p.stdout
    if "registered:" not in text:
        raise SystemExit(f"cannot read the tokenizer list from meshbench: {text[-500:]}")
    return [t.strip() for t in text.split("registered:")[1].strip().splitlines()[0].split(",") if t.strip()]


def make_token_dumps(meshbench: Path, files: list[Path], out: Path, jobs: int) -> list[str]:
    names = tokenizer_names(meshbench)
    for tok in names:
        for protocol in ("reference", "common"):
            d = out / f"{tok}.{protocol}"
            d.mkdir(parents=True, exist_ok=True)
            run([str(meshbench), "--threads", str(jobs), "tokenize", "--tokenizer", tok, "--protocol", protocol, "--out", str(d), *map(str, files)], ok_codes=(0, 1))
    return names


# --------------------------------------------------------------------------------------------------
# report


def _version(package: str) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(package)
    except PackageNotFoundError:
        return "?"


def fmt(x) -> str:
    if isinstance(x, float):
        return f"{x:.6g}"
    return str(x)


def write_report(out: Path, sections: list[tuple[str, str, list[Figure]]], failures: list[dict], facts: dict) -> int:
    out.mkdir(parents=True, exist_ok=True)
    figures = [f for _, _, figs in sections for f in figs]
    unexplained = sum(f.unexplained for f in figures)
    lines = ["# Cross-check of meshbench against the reference tools", ""]
    tools = ", ".join(f"{p} {_version(p)}" for p in ("pymeshlab", "trimesh", "manifold3d", "numpy", "scipy"))
    lines.append(f"Corpus: `{facts['corpus']}`, {facts['meshes']} meshes; {facts['meshbench_version']}; {tools}.")
    lines.append(f"Command: `{facts['command']}`")
    lines.append("")
    verdict = "**All figures agree** (every disagreement below is a documented, explained quirk)." if unexplained == 0 else f"**{unexplained} unexplained disagreement(s).**"
    lines.append(verdict)
    lines.append("")
    for title, note, figs in sections:
        lines.append(f"## {title}")
        lines.append("")
        if note:
            lines.append(note)
            lines.append("")
        if not figs or all(f.compared == 0 for f in figs):
            lines.append("Not run (see the note above).")
            lines.append("")
            continue
        lines.append("| figure | reference | meshbench | compared | agreeing | explained | unexplained | largest difference |")
        lines.append("|:---|:---|:---|---:|---:|---:|---:|---:|")
        for f in figs:
            expl = len(f.disagreements) - f.unexplained
            lines.append(f"| {f.name} | {f.tool} | {f.harness} | {f.compared} | {f.agreeing} | {expl} | {f.unexplained} | {fmt(f.largest_difference)} |")
        lines.append("")
        dis = [d for f in figs for d in f.disagreements]
        if dis:
            lines.append(f"Disagreements ({len(dis)}; first 200 listed here, all in crosscheck.csv):")
            lines.append("")
            lines.append("| mesh | figure | meshbench | reference | explanation |")
            lines.append("|:---|:---|---:|---:|:---|")
            for d in dis[:200]:
                lines.append(f"| {d['mesh']} | {d['figure']} | {fmt(d['meshbench'])} | {fmt(d['reference'])} | {d['explanation'] or '**unexplained**'} |")
            lines.append("")
    if failures:
        lines.append("## Meshes not compared")
        lines.append("")
        for f in failures:
            lines.append(f"* {f['mesh']}: meshbench `{f['meshbench']}`; reference `{f['reference']}`")
        lines.append("")
    lines.append("## Run facts")
    lines.append("")
    for k, v in facts.items():
        if k not in ("corpus", "meshes", "meshbench", "meshbench_version", "command"):
            lines.append(f"* {k}: {json.dumps(v) if isinstance(v, (dict, list)) else fmt(v)}")
    lines.append("")
    (out / "crosscheck.md").write_text("\n".join(lines))
    with open(out / "crosscheck.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["mesh", "figure", "meshbench", "reference", "explained", "explanation"])
        for f in figures:
            for d in f.disagreements:
                w.writerow([d["mesh"], d["figure"], d["meshbench"], d["reference"], d["explained"], d["explanation"]])
    summary = {
        "facts": facts,
        "unexplained": unexplained,
        "figures": [{"section": t, "figure": f.name, "reference": f.tool, "meshbench": f.harness, "compared": f.compared, "agreeing": f.agreeing,
                     "explained": len(f.disagreements) - f.unexplained, "unexplained": f.unexplained, "largest_difference": f.largest_difference}
                    for t, _, figs in sections for f in figs],
        "not_compared": failures,
    }
    with open(out / "crosscheck-summary.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(summary["figures"][0].keys()) if summary["figures"] else ["figure"])
        w.writeheader()
        for row in summary["figures"]:
            w.writerow(row)
    (out / "crosscheck.json").write_text(json.dumps(summary, indent=1, default=str))
    return unexplained


def glob_escape(s: str) -> str:
    import glob

    return glob.escape(s)


def eval_supports_dumps(meshbench: Path) -> bool:
    p = subprocess.run([str(meshbench), "eval", "--help"], capture_output=True, text=True)
    return p.returncode == 0 and "--dump-samples" in p.stdout


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--corpus", required=True, help="directory of mesh files (or its parent with obj/), or `builtin`")
    ap.add_argument("--out", required=True, type=Path, help="report folder (crosscheck.md, .csv, .json)")
    ap.add_argument("--meshbench", help="meshbench binary (default: $MESHBENCH_BIN, $CARGO_TARGET_DIR/release/meshbench)")
    ap.add_argument("--limit", type=int, help="only the first N meshes (sorted by name)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes / threads")
    ap.add_argument("--seq-limit", type=int, default=60, help="meshes (evenly spaced) for the sequence check; 0 = all, -1 = skip")
    ap.add_argument("--dist-limit", type=int, default=60, help="mesh pairs for the distance check; 0 = all, -1 = skip")
    ap.add_argument("--seeds", type=int, default=20, help="independent trimesh samplings per pair")
    ap.add_argument("--sample-dumps", type=Path, help="read existing `eval --dump-samples` output instead of running eval")
    args = ap.parse_args(argv)
    meshbench = find_meshbench(args.meshbench)
    t_start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="crosscheck-") as tmp:
        tmp = Path(tmp)
        files = list_meshes(args.corpus, meshbench, tmp)
        if args.limit:
            files = files[: args.limit]
        t0 = time.perf_counter()
        compat = meshbench_check(meshbench, files, ["--pymeshlab-compat", "--si-mode", "meshlab"], args.jobs)
        default = meshbench_check(meshbench, files, ["--si-mode", "meshlab"], args.jobs)
        noweld = meshbench_check(meshbench, files, ["--no-weld", "--si-mode", "meshlab"], args.jobs)
        merged = meshbench_check(meshbench, files, ["--weld", "pymeshlab", "--si-mode", "meshlab"], args.jobs)
        t_harness = time.perf_counter() - t0
        ref, ref_facts = reference_figures(files, args.jobs)
        topo_figs, failures = compare_topology(files, compat, default, noweld, ref, merged)
        pml = [f for f in topo_figs if f.tool.startswith("PyMeshLab")]
        tm = [f for f in topo_figs if f.tool == "trimesh"]
        m3 = [f for f in topo_figs if f.tool == "manifold3d"]
        sections = [
            ("PyMeshLab: topology and self-intersections", FIGURE_NOTES["pymeshlab"], pml),
            ("trimesh", FIGURE_NOTES["trimesh"], tm),
            ("manifold3d", FIGURE_NOTES["manifold3d"], m3),
        ]
        version = subprocess.run([str(meshbench), "--version"], capture_output=True, text=True).stdout.strip()
        facts = {"corpus": args.corpus, "meshes": len(files), "meshbench": str(meshbench), "meshbench_version": version or "meshbench (version unknown)",
                 "meshes_with_repeated_index_faces": sum(1 for r in compat.values() if r.get("faces_dropped_repeated_index", 0) > 0),
                 "meshes_with_welded_vertices": sum(1 for r in default.values() if r.get("vertices_merged", 0) > 0),
                 "command": "python python-checks/crosscheck.py " + " ".join(argv if argv is not None else sys.argv[1:]),
                 "meshbench_check_4_runs_s": round(t_harness, 2), **{k: (round(v, 2) if isinstance(v, float) else v) for k, v in ref_facts.items()}}
        pml_si = [ref[str(f)].get("pml_si_ms") for f in files if "pml_si_ms" in ref[str(f)]]
        pml_topo = [ref[str(f)].get("pml_topo_ms") for f in files if "pml_topo_ms" in ref[str(f)]]
        if pml_si:
            facts["pymeshlab_si_ms_median"] = round(float(np.median(pml_si)), 2)
            facts["pymeshlab_topo_ms_median"] = round(float(np.median(pml_topo)), 2)

        # sequences
        if args.seq_limit >= 0:
            sel = files if args.seq_limit == 0 or args.seq_limit >= len(files) else [files[i] for i in np.linspace(0, len(files) - 1, args.seq_limit).round().astype(int)]
            t0 = time.perf_counter()
            names = make_token_dumps(meshbench, sel, tmp / "tokens", args.jobs)
            seq_figs: list[Figure] = []
            per_tok = {}
            for d in sorted((tmp / "tokens").iterdir()):
                figs, f2 = check_token_dumps(d)
                per_tok.update(f2["per_tokenizer"])
                if not seq_figs:
                    seq_figs = figs
                else:
                    for acc, new in zip(seq_figs, figs):
                        acc.compared += new.compared
                        acc.agreeing += new.agreeing
                        acc.largest_difference = max(acc.largest_difference, new.largest_difference)
                        acc.disagreements += new.disagreements
            facts["sequence_meshes"] = len(sel)
            facts["sequence_tokenizers"] = names
            facts["sequence_round_trips_by_tokenizer"] = {k: f"{v[1]}/{v[0]}" for k, v in per_tok.items()}
            facts["sequence_check_s"] = round(time.perf_counter() - t0, 2)
            sections.append(("Sequences (token dumps)",
                             f"`meshbench tokenize --tokenizer T --protocol P --out DIR` for every registered tokenizer and both protocols on {len(sel)} meshes "
                             "(evenly spaced over the corpus order); numpy recomputes the round trip (multiset of decoded triangles, as grid corner "
                             "coordinates, equals the encoded one; sorted corners when the scheme does not keep orientation) and tokens / (9 N) with N "
                             "= the decoded face count. The round-trip row compares the harness's verdict with numpy's (a tokenizer that does not "
                             "round-trip on a mesh agrees as long as both say so; per-tokenizer round-trip counts are in the run facts).", seq_figs))

        # distances
        if args.dist_limit >= 0:
            if args.sample_dumps is not None:
                figs, dfacts = check_distance_dumps(args.sample_dumps)
                facts.update({f"distance_{k}": v for k, v in dfacts.items()})
                sections.append(("Distances (eval --dump-samples)", f"Existing dumps in `{args.sample_dumps}`; cKDTree recomputes CD/HD from exactly the dumped points (relative 1e-6).", figs))
            elif eval_supports_dumps(meshbench):
                t0 = time.perf_counter()
                sel = files if args.dist_limit == 0 or args.dist_limit >= len(files) else [files[i] for i in np.linspace(0, len(files) - 1, args.dist_limit).round().astype(int)]
                gt = tmp / "gt"
                gt.mkdir()
                for f in sel:
                    # a copy, not a symlink: a corpus folder does not follow symlinks that leave it
                    shutil.copyfile(f, gt / f.name)
                pert = tmp / "perturbed"
                run([str(meshbench), "perturb", "--in", str(gt), "--out", str(pert)], ok_codes=(0, 1))
                preds = [p for p in sorted(pert.iterdir()) if p.is_dir()]
                pred_args = [a for p in preds for a in ("--pred", f"{p.name}={p}")]
                dump_dir = tmp / "samples"
                base = [str(meshbench), "--threads", str(args.jobs), "eval", "--gt", str(gt), *pred_args]
                run([*base, "--out", str(tmp / "eval1"), "--dump-samples", str(dump_dir)], ok_codes=(0, 1))
                run([*base, "--out", str(tmp / "evalk"), "--repeats", str(args.seeds)], ok_codes=(0, 1))

                def mesh_for(method, stem, gt=gt, pert=pert):
                    g = next(iter(gt.glob(glob_escape(stem) + ".*")), None)
                    p = next(iter((pert / method).glob(glob_escape(stem) + ".*")), None)
                    return (g, p) if g and p else None

                figs, dfacts = check_distance_dumps(dump_dir)
                dumps = sorted(dump_dir.glob("*/*.json"))
                half = half_from_normalization(json.loads(dumps[0].read_text())["normalization"]) if dumps else 0.95
                n_samples = json.loads(dumps[0].read_text())["samples"] if dumps else 1024
                sfigs, sfacts = check_seeded_means(tmp / "evalk" / "rows.csv", mesh_for, args.seeds, n_samples, half)
                facts.update({f"distance_{k}": v for k, v in {**dfacts, **sfacts}.items()})
                facts["distance_check_s"] = round(time.perf_counter() - t0, 2)
                sections.append(("Distances (eval)",
                                 f"`meshbench perturb` on {len(sel)} meshes (evenly spaced), then `meshbench eval` of every perturbation. "
                                 "Same points: `eval --dump-samples` writes the normalised samples it used; cKDTree recomputes CD (sum of the two "
                                 "mean nearest-neighbour distances, unsquared) and HD (max of the two directed maxima) from exactly those points "
                                 "(relative tolerance 1e-6). Seeded: `eval --repeats "
                                 f"{args.seeds}` (mean and std over the harness's seeds) against {args.seeds} independent trimesh samplings of "
                                 "the same meshes under the same normalisation; agreement = the two means within 5 standard errors (HD, a maximum, is heavy-tailed: 4 gave chance failures in testing) "
                                 "(largest difference in standard errors). A Rust sampler cannot reproduce numpy's draws (metrics.md §2.8.6), "
                                 "so only the distributions are compared.", figs + sfigs))
            else:
                sections.append(("Distances (eval)", "**Not run**: this meshbench binary has no `eval --dump-samples`.", []))
        facts["total_wall_s"] = round(time.perf_counter() - t_start, 1)
        unexplained = write_report(args.out, sections, failures, facts)
    print(f"crosscheck: {len(files)} meshes, {unexplained} unexplained disagreement(s); report in {args.out / 'crosscheck.md'}")
    return 1 if unexplained else 0


if __name__ == "__main__":
    sys.exit(main())
