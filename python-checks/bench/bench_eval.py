"""Times the Python tools on the same meshes as `meshbench bench eval` (which calls this script).

PyMeshLab: each measurement is the FIRST call of its filter in a fresh process (metrics.md §2.8:
later calls in one process give wrong counts); we start `--fresh` processes per filter and report
the minimum. Only the filter call is timed (not import or load).
trimesh + scipy: area-weighted sampling of 1,024 points on each mesh (normalised on its own AABB to
longest side 1.9) + cKDTree CD/HD, median of `--runs` in this process.

Prints one JSON object: si_ms, topo_ms (minimum over the fresh processes), cdhd_ms (median), si_faces,
and every measurement: si_runs_ms, topo_runs_ms (one per fresh process), cdhd_runs_ms (one per run),
from which `meshbench bench eval` reports min / median / max.
"""
import argparse
import json
import subprocess
import sys
import time


def pymeshlab_one(path, what):
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(path)
    if what == "si":
        t = time.perf_counter()
        ms.compute_selection_by_self_intersections_per_face()
        dt = time.perf_counter() - t
        return {"ms": dt * 1e3, "faces": ms.current_mesh().selected_face_number()}
    t = time.perf_counter()
    ms.get_topological_measures()
    dt = time.perf_counter() - t
    return {"ms": dt * 1e3}


def cdhd_ms(mesh_path, pred_path, runs):
    import numpy as np
    import trimesh
    from scipy.spatial import cKDTree

    a = trimesh.load(mesh_path, process=False, force="mesh")
    b = trimesh.load(pred_path, process=False, force="mesh")

    def norm(m):
        lo, hi = m.vertices.min(0), m.vertices.max(0)
        m = m.copy()
        m.vertices = (m.vertices - (lo + hi) / 2) * (1.9 / (hi - lo).max())
        return m

    times = []
    for i in range(runs + 1):
        t = time.perf_counter()
        pa = trimesh.sample.sample_surface(norm(a), 1024, seed=i)[0]
        pb = trimesh.sample.sample_surface(norm(b), 1024, seed=1000 + i)[0]
        dab = cKDTree(pb).query(pa)[0]
        dba = cKDTree(pa).query(pb)[0]
        cd = dab.mean() + dba.mean()
        hd = max(dab.max(), dba.max())
        dt = time.perf_counter() - t
        if i:  # first run warms imports / caches
            times.append(dt)
    runs_ms = [t * 1e3 for t in times]
    times.sort()
    return times[len(times) // 2] * 1e3, float(cd), float(hd), runs_ms


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mesh", required=True)
    ap.add_argument("--pred", required=True)
    ap.add_argument("--runs", type=int, default=21)
    ap.add_argument("--fresh", type=int, default=3)
    ap.add_argument("--one", choices=["si", "topo"])
    a = ap.parse_args()
    if a.one:
        print(json.dumps(pymeshlab_one(a.mesh, a.one)))
        return
    out = {}
    for what in ("si", "topo"):
        best = None
        runs = []
        for _ in range(a.fresh):
            r = subprocess.run([sys.executable, __file__, "--mesh", a.mesh, "--pred", a.pred, "--one", what],
                               capture_output=True, text=True, check=True)
            v = json.loads(r.stdout)
            runs.append(v["ms"])
            if best is None or v["ms"] < best["ms"]:
                best = v
        out[f"{what}_ms"] = best["ms"]
        out[f"{what}_runs_ms"] = runs
        if what == "si":
            out["si_faces"] = best["faces"]
    out["cdhd_ms"], out["cd"], out["hd"], out["cdhd_runs_ms"] = cdhd_ms(a.mesh, a.pred, a.runs)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
