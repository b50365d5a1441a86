"""`meshbench eval-points --protocol NAME` and `meshbench eval --protocol all --json …
--dump-samples DIR` against the recipes of shared/reference/protocols.md, recomputed here in
numpy/scipy (trimesh for BER and face_ratio) from the same points: the fixed golden points
(shared/golden/protocols/points/*.npz) and the points eval dumps on the golden mesh pairs, and
against point-cloud-utils for BPT (in requirements.txt; skipped only if it is not installed).
Skips (with the reason) when ../shared is absent.

The float32 protocols (MeshAnythingV2, Mesh R-CNN) are recomputed in float64 from the float32
points, so they are compared at float32 tolerances; the float64 ones to 1e-12 relative.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from conftest import SHARED

POINTS = SHARED / "golden" / "protocols" / "points"

pytestmark = pytest.mark.skipif(not POINTS.is_dir(), reason=f"{POINTS} not found (shared data absent)")


def run_eval_points(meshbench: Path, protocol: str, tmp: Path) -> dict[str, dict[str, float]]:
    files = sorted(POINTS.glob("*.npz"))
    out = tmp / f"{protocol}.json"
    subprocess.run([str(meshbench), "eval-points", "--protocol", protocol, "--json", str(out), *map(str, files)], check=True, capture_output=True)
    doc = json.loads(out.read_text())
    assert "failed" not in doc
    rows = {r["id"]: r["metrics"] for r in doc["rows"]}
    assert sorted(rows) == [f.stem for f in files]
    assert all(r["protocol"] == protocol for r in doc["rows"])
    return rows


def load(f: Path):
    z = np.load(f)
    return {k: z[k] for k in z.files}


def own_box(p, bounds, side=1.9):
    c = (bounds[0] + bounds[1]) / 2
    s = (bounds[1] - bounds[0]).max()
    return (p - c) * (side / s)


def nn(a, b):
    """distance and index of the nearest point of b for each point of a"""
    d, i = cKDTree(b).query(a, k=1)
    return d, i


def close(a, b, rel):
    assert abs(a - b) <= rel * max(abs(b), 1e-300), f"{a!r} vs {b!r}"


@pytest.mark.parametrize("protocol", ["bpt", "nautilus", "freemesh"])
def test_own_box_protocols(meshbench, tmp_path, protocol):
    got = run_eval_points(meshbench, protocol, tmp_path)
    for f in sorted(POINTS.glob("*.npz")):
        z = load(f)
        a = own_box(z["pred_p"], z["pred_bounds"])
        b = own_box(z["gt_p"], z["gt_bounds"])
        dab, _ = nn(a, b)
        dba, _ = nn(b, a)
        m = got[f.stem]
        close(m["CD"], dab.mean() + dba.mean(), 1e-12)
        close(m["HD"], max(dab.max(), dba.max()), 1e-12)
        if protocol == "bpt":
            close(m["CD_dir_pred_to_gt"], dab.mean(), 1e-12)
            close(m["CD_dir_gt_to_pred"], dba.mean(), 1e-12)


def test_bpt_with_point_cloud_utils(meshbench, tmp_path):
    pcu = pytest.importorskip("point_cloud_utils", reason="point-cloud-utils not installed")
    got = run_eval_points(meshbench, "bpt", tmp_path)
    for f in sorted(POINTS.glob("*.npz")):
        z = load(f)
        a = own_box(z["pred_p"], z["pred_bounds"])
        b = own_box(z["gt_p"], z["gt_bounds"])
        # BPT metrics.py: hausdorff_distance(sample, ref), chamfer_distance(sample, ref)
        close(got[f.stem]["HD"], pcu.hausdorff_distance(a, b), 1e-12)
        close(got[f.stem]["CD"], pcu.chamfer_distance(a, b), 1e-12)


def test_meshanythingv2(meshbench, tmp_path):
    got = run_eval_points(meshbench, "meshanythingv2", tmp_path)
    for f in sorted(POINTS.glob("*.npz")):
        z = load(f)
        c = (z["gt_bounds"][0] + z["gt_bounds"][1]) / 2
        s = (z["gt_bounds"][1] - z["gt_bounds"][0]).max()
        g, p = (z["gt_p"] - c) / s, (z["pred_p"] - c) / s
        exact = nn(g, p)[0].mean() + nn(p, g)[0].mean()
        m = got[f.stem]
        close(m["CD_exact_f64"], exact, 1e-12)
        # float32 matmul path: within float32 rounding of the exact value
        assert abs(m["CD"] - exact) <= 1e-6
        g32 = g.astype(np.float32)
        x = np.concatenate([-2 * g32, (g32 * g32).sum(1, keepdims=True), np.ones((len(g32), 1), np.float32)], 1)
        y = np.concatenate([g32, np.ones((len(g32), 1), np.float32), (g32 * g32).sum(1, keepdims=True)], 1)
        self_floor = np.sqrt(np.maximum(x @ y.T, 1e-30)).min(1).mean() * 2
        # the float32 floor is rounding noise: same order of magnitude, not the same bits
        assert 0.2 * self_floor <= m["CD_self_gt"] <= 5 * self_floor + 1e-12


def test_meshrcnn(meshbench, tmp_path):
    got = run_eval_points(meshbench, "meshrcnn", tmp_path)
    for f in sorted(POINTS.glob("*.npz")):
        z = load(f)
        k = 10.0 / (z["gt_bounds"][1] - z["gt_bounds"][0]).max()
        a = (z["pred_p"] * k).astype(np.float32).astype(np.float64)
        b = (z["gt_p"] * k).astype(np.float32).astype(np.float64)
        dab, iab = nn(a, b)
        dba, iba = nn(b, a)
        m = got[f.stem]
        close(m["Chamfer-L2"], (dab**2).mean() + (dba**2).mean(), 1e-5)
        na, nb = z["pred_n"], z["gt_n"]
        cab = (na * nb[iab]).sum(1)
        cba = (nb * na[iba]).sum(1)
        close(m["NormalConsistency"], 0.5 * (cab.mean() + cba.mean()), 1e-5)
        close(m["AbsNormalConsistency"], 0.5 * (np.abs(cab).mean() + np.abs(cba).mean()), 1e-5)
        for t in [0.1, 0.2, 0.3, 0.4, 0.5]:
            P = 100.0 * (dab < t).mean()
            R = 100.0 * (dba < t).mean()
            key = f"{t:.6f}"
            # float32 distances: a point within float32 rounding of τ may flip (one point = 0.098 %)
            assert abs(m[f"Precision@{key}"] - P) <= 0.1 + 1e-4
            assert abs(m[f"Recall@{key}"] - R) <= 0.1 + 1e-4
            assert abs(m[f"F1@{key}"] - 2 * P * R / (P + R + 1e-8)) <= 0.1 + 1e-4


def test_pivotmesh(meshbench, tmp_path):
    got = run_eval_points(meshbench, "pivotmesh", tmp_path)

    def pc_norm(p):
        p = p - p.mean(0)
        return p / np.sqrt((p**2).sum(1)).max()

    for f in sorted(POINTS.glob("*.npz")):
        z = load(f)
        g, p = pc_norm(z["gt_p"]), pc_norm(z["pred_p"])
        cd = (nn(g, p)[0] ** 2).mean() + (nn(p, g)[0] ** 2).mean()
        close(got[f.stem]["CD_sq_pair"], cd, 1e-11)


# ---------------------------------------------------------------------------------------------
# `meshbench eval --protocol all --json … --dump-samples DIR` on golden mesh pairs: every preset's
# per-pair figures recomputed from the dumped points (and the meshes, for BER / TS / face_ratio)
# with the recipes of protocols.md, and every method mean from those per-pair values.

MESHES = SHARED / "golden" / "protocols" / "meshes"
PAIR_IDS = ["m00a", "m00c", "m01b", "m02a"]
OWN_BOX = {"nautilus", "bpt", "freemesh"}


@pytest.fixture(scope="module")
def eval_all(meshbench, tmp_path_factory):
    if not MESHES.is_dir():
        pytest.skip(f"{MESHES} not found (shared data absent)")
    tmp = tmp_path_factory.mktemp("eval_protocols")
    gt, pred = tmp / "gt", tmp / "pred"
    gt.mkdir()
    pred.mkdir()
    for i in PAIR_IDS:
        (gt / f"{i}.obj").write_bytes((MESHES / f"{i}_gt.obj").read_bytes())
        (pred / f"{i}.obj").write_bytes((MESHES / f"{i}_pred.obj").read_bytes())
    # one ground truth whose prediction is broken (zero area): listed, not in the means
    (gt / "zz.obj").write_bytes((MESHES / "m03a_gt.obj").read_bytes())
    (pred / "zz.obj").write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    summary, dump = tmp / "summary.json", tmp / "dump"
    p = subprocess.run(
        [str(meshbench), "eval", "--gt", str(gt), "--pred", f"m={pred}", "--protocol", "all",
         "--json", str(summary), "--out", str(tmp / "out"), "--dump-samples", str(dump)],
        capture_output=True, text=True)
    assert p.returncode == 1, p.stderr  # the broken pair
    assert p.stderr.count("zz.obj") == 7, p.stderr  # once per protocol
    return json.loads(summary.read_text()), dump


def dumped(dump: Path, protocol: str, stem: str):
    d = json.loads((dump / protocol / "m" / f"{stem}.json").read_text())
    return {k: np.asarray(v, dtype=np.float64) if k in ("gt_p", "gt_n", "pred_p", "pred_n", "gt_bounds", "pred_bounds") else v
            for k, v in d.items()}


def own_box_metrics(z):
    a, b = own_box(z["pred_p"], z["pred_bounds"]), own_box(z["gt_p"], z["gt_bounds"])
    dab, dba = nn(a, b)[0], nn(b, a)[0]
    return {"CD": dab.mean() + dba.mean(), "HD": max(dab.max(), dba.max()),
            "CD_dir_pred_to_gt": dab.mean(), "CD_dir_gt_to_pred": dba.mean(),
            "cd_pred_to_gt": dab.mean(), "cd_gt_to_pred": dba.mean()}


def nc(na, nb, iab, iba):
    def cos(u, v):
        return (u * v).sum(1) / (np.maximum(np.linalg.norm(u, axis=1), 1e-8) * np.maximum(np.linalg.norm(v, axis=1), 1e-8))
    cab, cba = cos(na, nb[iab]), cos(nb, na[iba])
    return 0.5 * (cab.mean() + cba.mean()), 0.5 * (np.abs(cab).mean() + np.abs(cba).mean())


def ber(path: Path, process: bool) -> float:
    """FreeMesh cal_boundary_edge: face-edges whose unordered pair occurs once / 3F."""
    trimesh = pytest.importorskip("trimesh")
    m = trimesh.load(path, force="mesh", process=process)
    e = np.sort(m.edges, axis=1)
    _, inv, counts = np.unique(e, axis=0, return_inverse=True, return_counts=True)
    return float((counts[inv.ravel()] == 1).sum()) / (3 * len(m.faces))


def cleaned_faces(path: Path) -> int:
    """MeshAnythingV2 write_gt's trimesh clean-up (protocols.md §2 step 1), then the face count."""
    trimesh = pytest.importorskip("trimesh")
    m = trimesh.load(path, force="mesh", process=False)
    m.merge_vertices()
    m.update_faces(m.nondegenerate_faces())
    m.update_faces(m.unique_faces())
    m.remove_unreferenced_vertices()
    return len(m.faces)


def recompute(protocol: str, z, pred_file: Path, gt_file: Path) -> dict[str, float]:
    if protocol in OWN_BOX:
        out = own_box_metrics(z)
        if protocol == "freemesh":
            out["BER"] = ber(pred_file, True)
            out["BER_noprocess"] = ber(pred_file, False)
            out["TS"] = 15.0  # every golden prediction is all-triangle: the peer's score is exactly 15.0
        return out
    if protocol == "meshanythingv2":
        c = (z["gt_bounds"][0] + z["gt_bounds"][1]) / 2
        s = (z["gt_bounds"][1] - z["gt_bounds"][0]).max()
        g, p = (z["gt_p"] - c) / s, (z["pred_p"] - c) / s
        return {"CD_exact_f64": nn(g, p)[0].mean() + nn(p, g)[0].mean(),
                "face_ratio": cleaned_faces(pred_file) / cleaned_faces(gt_file)}
    if protocol == "treemeshgpt":
        c = (z["gt_bounds"][0] + z["gt_bounds"][1]) / 2
        diag = np.linalg.norm(z["gt_bounds"][1] - z["gt_bounds"][0]) + 1e-6
        a, b = (z["pred_p"] - c) / diag, (z["gt_p"] - c) / diag
        (dab, iab), (dba, iba) = nn(a, b), nn(b, a)
        n, absn = nc(z["pred_n"], z["gt_n"], iab, iba)
        return {"CD": dab.mean() + dba.mean(), "NC": n, "AbsNC": absn}
    if protocol == "pivotmesh":
        def pc_norm(q):
            q = q - q.mean(0)
            return q / np.sqrt((q**2).sum(1)).max()
        g, p = pc_norm(z["gt_p"]), pc_norm(z["pred_p"])
        return {"CD_sq_pair": (nn(g, p)[0] ** 2).mean() + (nn(p, g)[0] ** 2).mean()}
    raise AssertionError(protocol)


@pytest.mark.parametrize("protocol", ["nautilus", "bpt", "freemesh", "meshanythingv2", "treemeshgpt", "pivotmesh", "meshrcnn"])
def test_eval_protocol_recomputed_from_dumped_points(eval_all, protocol):
    summary, dump = eval_all
    doc = next(d for d in summary["protocols"] if d["protocol"] == protocol)
    assert doc["verified"] == (protocol != "treemeshgpt")
    rows = doc["rows"]
    assert [r["stem"] for r in rows] == PAIR_IDS + ["zz"]  # every input, with its status
    assert rows[-1]["status"].startswith("error: ") and "zz.obj" in rows[-1]["status"]
    assert all(r["status"] == "ok" for r in rows[:-1])
    per_pair: dict[str, list[float]] = {}
    for r in rows[:-1]:
        z = dumped(dump, protocol, r["stem"])
        assert z["metrics"] == r["metrics"]
        n = len(z["gt_p"])
        assert n == len(z["pred_p"]) == doc["samples"]
        got = r["metrics"]
        if protocol == "meshrcnn":
            k = 10.0 / (z["gt_bounds"][1] - z["gt_bounds"][0]).max()
            a = (z["pred_p"] * k).astype(np.float32).astype(np.float64)
            b = (z["gt_p"] * k).astype(np.float32).astype(np.float64)
            (dab, iab), (dba, iba) = nn(a, b), nn(b, a)
            close(got["Chamfer-L2"], (dab**2).mean() + (dba**2).mean(), 1e-5)
            n_, absn = nc(z["pred_n"], z["gt_n"], iab, iba)
            close(got["NormalConsistency"], n_, 1e-5)
            close(got["AbsNormalConsistency"], absn, 1e-5)
            for t in [0.1, 0.2, 0.3, 0.4, 0.5]:
                P, R = 100.0 * (dab < t).mean(), 100.0 * (dba < t).mean()
                key = f"{t:.6f}"
                one = 100.0 / n + 1e-9  # a float32 distance within rounding of τ may flip one point
                assert abs(got[f"Precision@{key}"] - P) <= one
                assert abs(got[f"Recall@{key}"] - R) <= one
        else:
            want = recompute(protocol, z, Path(r["pred_file"]), Path(r["gt_file"]))
            for name, w in want.items():
                if name in got:
                    close(got[name], w, 1e-12)
            assert set(got) - set(want) <= {"CD", "CD_self_gt"}, sorted(got)
            if protocol == "meshanythingv2":
                assert abs(got["CD"] - want["CD_exact_f64"]) <= 1e-6  # the float32 matmul path
        for name, v in got.items():
            per_pair.setdefault(name, []).append(v)
    # the method means (meshbench's aggregation: over the evaluated pairs; the failure counted)
    (m,) = doc["methods"]
    assert (m["n_expected"], m["n_evaluated"]) == (5, 4)
    assert [f[0] for f in m["failures"]] == ["zz"]
    means = {x["name"]: x["mean"] for x in m["metrics"]}
    for name, vals in per_pair.items():
        close(means[name], float(np.mean(vals)), 1e-12)
    if protocol == "meshanythingv2":
        assert means["success_ratio"] == 4 / 5


def test_bpt_eval_with_point_cloud_utils(eval_all):
    pcu = pytest.importorskip("point_cloud_utils", reason="point-cloud-utils not installed")
    summary, dump = eval_all
    doc = next(d for d in summary["protocols"] if d["protocol"] == "bpt")
    for r in doc["rows"][:-1]:
        z = dumped(dump, "bpt", r["stem"])
        a, b = own_box(z["pred_p"], z["pred_bounds"]), own_box(z["gt_p"], z["gt_bounds"])
        # BPT metrics.py: hausdorff_distance(sample, ref), chamfer_distance(sample, ref)
        close(r["metrics"]["HD"], pcu.hausdorff_distance(a, b), 1e-12)
        close(r["metrics"]["CD"], pcu.chamfer_distance(a, b), 1e-12)


def test_side_by_side_ranks_follow_the_means(eval_all):
    summary, _ = eval_all
    side = summary["side_by_side"]
    assert side["methods"] == ["m"]
    for c in side["columns"]:
        assert c["ranks"] == [1] or c["values"] == [None], c
    assert any(c["protocol"] == "treemeshgpt" and not c["verified"] for c in side["columns"])
