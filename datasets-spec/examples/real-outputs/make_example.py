"""Builds this example from two CC0 meshes of ../shared/corpus (standard library only; rerun from
the repository root: `python3 datasets-spec/examples/real-outputs/make_example.py`).

What it writes, mimicking the published outputs of point-cloud-conditioned generators:
* gt/003.xyz — 2,048 surface points of the dolphin with face normals (x y z nx ny nz), in [-1, 1];
* gt/007.npy — 2,048 points of the lever with normals, shape (2048, 6), float16 (MeshAnything's form);
* gen_a/pc_cond_003.obj, gen_a/pc_cond_007.obj — the meshes in a z-up frame, (x, y, z) -> (x, -z, y),
  named unlike their clouds;
* gen_b/003_seed1.obj, gen_b/003_seed2.obj — two predictions conditioned on the same cloud 003: the
  dolphin as is, and a truncated one (only the faces whose centroid lies in the lower 55 % of the
  longest axis);
* pairs.csv — the pair list.
Deterministic (fixed seeds); byte-identical on every run.
"""

import random
import struct
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
CORPUS = HERE.parents[2] / ".." / "shared" / "corpus" / "obj"
MESHES = {"003": "quaternius__fish_pack__Dolphin.obj", "007": "quaternius__cyberpunk_pack__Lever.obj"}
POINTS = 2048


def read_obj(path):
    v, f = [], []
    for line in path.read_text().splitlines():
        p = line.split()
        if p and p[0] == "v":
            v.append([float(x) for x in p[1:4]])
        elif p and p[0] == "f":
            f.append([int(x.split("/")[0]) - 1 for x in p[1:4]])
    return v, f


def normalise(v):
    lo = [min(p[k] for p in v) for k in range(3)]
    hi = [max(p[k] for p in v) for k in range(3)]
    c = [(lo[k] + hi[k]) / 2 for k in range(3)]
    s = 2.0 / max(hi[k] - lo[k] for k in range(3))
    return [[(p[k] - c[k]) * s for k in range(3)] for p in v]


def sub(a, b):
    return [a[k] - b[k] for k in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def sample(v, f, n, seed):
    rng = random.Random(seed)
    normals, areas = [], []
    for a, b, c in f:
        x = cross(sub(v[b], v[a]), sub(v[c], v[a]))
        l = sum(t * t for t in x) ** 0.5
        areas.append(l / 2)
        normals.append([t / l for t in x] if l > 0 else [0.0, 0.0, 0.0])
    faces = rng.choices(range(len(f)), weights=areas, k=n)
    out = []
    for i in faces:
        r1, r2 = rng.random(), rng.random()
        if r1 + r2 > 1:
            r1, r2 = 1 - r1, 1 - r2
        a, b, c = (v[j] for j in f[i])
        p = [a[k] + r1 * (b[k] - a[k]) + r2 * (c[k] - a[k]) for k in range(3)]
        out.append(p + normals[i])
    return out


def write_obj(path, v, f):
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [f"v {p[0]!r} {p[1]!r} {p[2]!r}" for p in v] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f]
    path.write_text("\n".join(lines) + "\n")


def write_xyz(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("# x y z nx ny nz\n" + "".join(" ".join(f"{x:.6f}" for x in r) + "\n" for r in rows))


def write_npy_f16(path, rows):
    header = "{'descr': '<f2', 'fortran_order': False, 'shape': (%d, %d), }" % (len(rows), len(rows[0]))
    header += " " * (63 - (10 + len(header)) % 64) + "\n"
    body = b"".join(struct.pack("<%de" % len(r), *r) for r in rows)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode() + body)


def z_up(v):
    return [[p[0], -p[2], p[1]] for p in v]


def main():
    if not CORPUS.is_dir():
        sys.exit(f"{CORPUS}: the shared corpus is needed to rebuild the example")
    meshes = {}
    for stem, name in MESHES.items():
        v, f = read_obj(CORPUS / name)
        meshes[stem] = (normalise(v), f)
    v, f = meshes["003"]
    write_xyz(HERE / "gt" / "003.xyz", sample(v, f, POINTS, 3))
    v7, f7 = meshes["007"]
    write_npy_f16(HERE / "gt" / "007.npy", sample(v7, f7, POINTS, 7))
    write_obj(HERE / "gen_a" / "pc_cond_003.obj", z_up(v), f)
    write_obj(HERE / "gen_a" / "pc_cond_007.obj", z_up(v7), f7)
    write_obj(HERE / "gen_b" / "003_seed1.obj", v, f)
    # Truncated along the longest axis: the faces whose centroid lies below 0.1 of [-1, 1].
    axis = max(range(3), key=lambda k: max(p[k] for p in v) - min(p[k] for p in v))
    kept = [t for t in f if sum(v[j][axis] for j in t) / 3 < 0.1]
    write_obj(HERE / "gen_b" / "003_seed2.obj", v, kept)
    (HERE / "pairs.csv").write_text(
        "method,pred,gt,transform\n"
        "gen_a,gen_a/pc_cond_003.obj,gt/003.xyz,\n"
        "gen_a,gen_a/pc_cond_007.obj,gt/007.npy,\n"
        "gen_b,gen_b/003_seed1.obj,gt/003.xyz,\n"
        "gen_b,gen_b/003_seed2.obj,gt/003.xyz,\n"
    )


if __name__ == "__main__":
    main()
