"""PyMeshLab `meshing_merge_close_vertices` on hand-made near-duplicate clusters and a few corpus
meshes, written as JSON fixtures for meshbench's port (`mesh/src/prep/merge_close.rs`, checked by
`mesh/tests/merge_close_pymeshlab.rs`).

    python python-checks/merge_close/make_fixtures.py [--corpus ../shared/corpus/obj] [--out FILE]

Each case stores the input (f64 vertices, int faces), the PercentageValue passed, the absolute
radius it stands for (diag/100 * pct/100, f32, as PyMeshLab converts it) and PyMeshLab's output
(vertex_matrix, face_matrix). Inputs are fed to PyMeshLab as given (no unreferenced-vertex removal).
`python-checks/tests/test_merge_close.py` re-runs PyMeshLab and compares with the stored outputs.
"""
import argparse
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_OUT = os.path.join(HERE, "..", "..", "mesh", "tests", "data", "merge_close_pymeshlab.json")
CORPUS_MESHES = [
    "kenney__Castle_Kit_1.0___Models__stairsStone.obj",
    "kenney__Platformer_Kit_1.0___Models__GLTF_format__spikes.obj",
    "kenney__Space_Kit_1.0___Models__satelliteDishAntenna.obj",
    "kenney_starter__Starter-Kit-City-Builder__models__grass-trees-tall.obj",
    "quaternius__real_time_strategy_pack__Farm_FirstAge_Level1.obj",
]


def read_obj(path):
    """Plain OBJ reader: `v x y z` as float, `f` records fan-triangulated, 1-based or negative."""
    verts, faces = [], []
    with open(path) as fh:
        for line in fh:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                verts.append([float(parts[1]), float(parts[2]), float(parts[3])])
            elif parts[0] == "f":
                idx = []
                for p in parts[1:]:
                    i = int(p.split("/")[0])
                    idx.append(i - 1 if i > 0 else len(verts) + i)
                for k in range(1, len(idx) - 1):
                    faces.append([idx[0], idx[k], idx[k + 1]])
    return verts, faces


def hand_cases():
    rng = np.random.default_rng(12)
    cases = []
    # chain along x: spacing just under the radius, so visiting order decides who survives
    chain = [[i * 0.6, 0.0, 0.0] for i in range(12)] + [[0.0, 50.0, 0.0], [0.0, 0.0, 50.0]]
    faces = [[i, i + 1, 12] for i in range(11)] + [[i, 13, i + 1] for i in range(11)]
    cases.append(("chain_forward", chain, faces, 100.0))
    order = list(rng.permutation(12)) + [12, 13]
    inv = {int(o): k for k, o in enumerate(order)}
    cases.append(("chain_shuffled", [chain[int(o)] for o in order], [[inv[a], inv[b], inv[c]] for a, b, c in faces], 100.0))
    # dense random clusters around a few centres, plus exact duplicates
    pts, tri = [], []
    for c in range(6):
        centre = rng.uniform(-1, 1, 3)
        for _ in range(25):
            pts.append((centre + rng.normal(0, 0.01, 3)).tolist())
    pts += [list(p) for p in pts[:10]]
    n = len(pts)
    for _ in range(300):
        tri.append([int(x) for x in rng.choice(n, 3, replace=False)])
    for pct in (1.0, 30.0, 100.0):
        cases.append((f"clusters_pct{pct:g}", pts, tri, pct))
    return cases


def run_pymeshlab(verts, faces, pct):
    import pymeshlab as pml

    ms = pml.MeshSet()
    ms.add_mesh(pml.Mesh(vertex_matrix=np.asarray(verts, dtype=np.float64),
                         face_matrix=np.asarray(faces, dtype=np.int32).reshape(-1, 3)))
    ms.meshing_merge_close_vertices(threshold=pml.PercentageValue(pct))
    m = ms.current_mesh()
    return m.vertex_matrix().tolist(), m.face_matrix().astype(int).tolist()


def build(corpus):
    cases = []
    todo = hand_cases()
    if corpus:
        for name in CORPUS_MESHES:
            v, f = read_obj(os.path.join(corpus, name))
            used = sorted({i for t in f for i in t})
            remap = {o: k for k, o in enumerate(used)}
            v = [v[i] for i in used]
            f = [[remap[i] for i in t] for t in f]
            for pct in (1.0, 100.0):
                todo.append((f"{name}:pct{pct:g}", v, f, pct))
    for name, v, f, pct in todo:
        out_v, out_f = run_pymeshlab(v, f, pct)
        cases.append({"name": name, "percentage": pct, "vertices": v, "faces": f,
                      "out_vertices": out_v, "out_faces": out_f})
    from importlib.metadata import version

    return {"pymeshlab": version("pymeshlab"),
            "note": "PyMeshLab meshing_merge_close_vertices(threshold=PercentageValue(percentage)) on the input as given",
            "cases": cases}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--corpus", default=os.path.join(HERE, "..", "..", "..", "shared", "corpus", "obj"))
    ap.add_argument("--out", default=DEFAULT_OUT)
    a = ap.parse_args()
    corpus = a.corpus if os.path.isdir(a.corpus) else None
    if corpus is None:
        print(f"corpus {a.corpus} not found: hand-made cases only", file=sys.stderr)
    data = build(corpus)
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as fh:
        json.dump(data, fh)
    print(f"{len(data['cases'])} cases -> {a.out}")


if __name__ == "__main__":
    main()
