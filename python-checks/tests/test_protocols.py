"""`meshbench eval-points --protocol NAME` against the recipes of shared/reference/protocols.md,
recomputed here in numpy/scipy from the same fixed points (shared/golden/protocols/points/*.npz),
and against point-cloud-utils for BPT when it is installed. Skips (with the reason) when
../shared is absent.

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
