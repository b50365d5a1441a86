"""Benchmarks of the Python package, all in one run (``python -m meshbench.bench``):

1. tokenizing a corpus from Python vs the ``meshbench tokenize --json`` CLI on the same files
   (the binding's overhead; both on all cores): the builtin corpus (written as OBJ by the CLI) and,
   when present, the shared corpus (``../shared/corpus/obj``);
2. ``sample_surface`` ×2 + ``chamfer_hausdorff`` vs trimesh + scipy (cKDTree) on one pair;
3. ``check`` (topology + self-intersection) vs PyMeshLab on the same mesh.

Every figure is min / median / max over ``--repeats`` timed runs. Tools that are not installed
(trimesh, scipy, pymeshlab) are reported as such, never replaced by a guess.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable, Optional

import numpy as np

import meshbench


def find_cli(explicit: Optional[str]) -> Optional[Path]:
    candidates = [explicit, os.environ.get("MESHBENCH_BIN")]
    if os.environ.get("CARGO_TARGET_DIR"):
        candidates.append(str(Path(os.environ["CARGO_TARGET_DIR"]) / "release" / "meshbench"))
    candidates.append(str(Path.home() / ".cache" / "meshbench" / "target" / "release" / "meshbench"))
    candidates.append(shutil.which("meshbench"))
    for c in candidates:
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return Path(c)
    return None


def timed(fn: Callable[[], object], repeats: int, warmup: int = 1) -> list[float]:
    for _ in range(warmup):
        fn()
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return out


def mmm(ts: list[float], scale: float = 1e3) -> str:
    return f"{min(ts) * scale:.2f} / {statistics.median(ts) * scale:.2f} / {max(ts) * scale:.2f}"


def bench_tokenize(cli: Optional[Path], files: list[Path], tokenizers: list[str], repeats: int, label: str) -> list[str]:
    lines = [
        f"### Tokenize {label} ({len(files)} meshes, all cores; ms min / median / max)",
        "",
        "| tokenizer | CLI `tokenize --json` | Python `tokenize_many(paths)` | overhead (median) | Python on loaded meshes |",
        "|---|---:|---:|---:|---:|",
    ]
    meshes = meshbench.tokenize_many([str(f) for f in files[:1]])  # import / pool warm-up
    loaded = [meshbench.load(f) for f in files]
    meshes = [m for m in loaded if isinstance(m, meshbench.Mesh)]
    for name in tokenizers:
        py = timed(lambda: meshbench.tokenize_many([str(f) for f in files], tokenizer=name, on_error="return"), repeats)
        mem = timed(lambda: meshbench.tokenize_many(meshes, tokenizer=name, on_error="return"), repeats)
        if cli is not None:
            cmd = [str(cli), "tokenize", "--tokenizer", name, "--json", *map(str, files)]
            c = timed(lambda: subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL), repeats)
            over = f"{(statistics.median(py) / statistics.median(c) - 1) * 100:+.1f} %"
            lines.append(f"| {name} | {mmm(c)} | {mmm(py)} | {over} | {mmm(mem)} |")
        else:
            lines.append(f"| {name} | (CLI not found) | {mmm(py)} | – | {mmm(mem)} |")
    return lines + [""]


def bench_distance(mesh_a: "meshbench.Mesh", mesh_b: "meshbench.Mesh", repeats: int, n: int) -> list[str]:
    lines = [f"### sample {n} points on each of two meshes + CD/HD ({len(mesh_a.faces)} / {len(mesh_b.faces)} faces; ms min / median / max)", ""]

    def ours():
        a = meshbench.sample_surface(mesh_a, n=n, seed=1)
        b = meshbench.sample_surface(mesh_b, n=n, seed=2)
        return meshbench.chamfer_hausdorff(a, b)

    t_ours = timed(ours, repeats)
    lines.append(f"| tool | time |\n|---|---:|\n| meshbench | {mmm(t_ours)} |")
    try:
        import trimesh
        from scipy.spatial import cKDTree
    except ImportError as e:
        lines.append(f"| trimesh + scipy | not installed ({e.name}) |")
        return lines + [""]
    ta = trimesh.Trimesh(mesh_a.vertices, mesh_a.faces, process=False)
    tb = trimesh.Trimesh(mesh_b.vertices, mesh_b.faces, process=False)

    def theirs():
        a, _ = trimesh.sample.sample_surface(ta, n, seed=1)
        b, _ = trimesh.sample.sample_surface(tb, n, seed=2)
        da, _ = cKDTree(b).query(a)
        db, _ = cKDTree(a).query(b)
        return da.mean() + db.mean(), max(da.max(), db.max())

    t_theirs = timed(theirs, repeats)
    ratio = statistics.median(t_theirs) / statistics.median(t_ours)
    lines.append(f"| trimesh + scipy (cKDTree) | {mmm(t_theirs)} ({ratio:.1f}× meshbench) |")
    return lines + [""]


def bench_check(mesh: "meshbench.Mesh", path: Path, repeats: int) -> list[str]:
    lines = [f"### check: topology + self-intersection ({len(mesh.faces)} faces, `{path.name}`; ms min / median / max)", ""]
    t_ours = timed(lambda: meshbench.check(mesh, weld="pymeshlab"), repeats)
    lines.append(f"| tool | time |\n|---|---:|\n| meshbench `check(weld=\"pymeshlab\")` | {mmm(t_ours)} |")
    try:
        import pymeshlab
    except ImportError:
        lines.append("| PyMeshLab | not installed |")
        return lines + [""]
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(path))

    def theirs():
        ms.get_topological_measures()
        ms.compute_selection_by_self_intersections_per_face()
        return ms.current_mesh().selected_face_number()

    t_theirs = timed(theirs, repeats)
    ratio = statistics.median(t_theirs) / statistics.median(t_ours)
    lines.append(f"| PyMeshLab (`get_topological_measures` + `compute_selection_by_self_intersections_per_face`) | {mmm(t_theirs)} ({ratio:.1f}× meshbench) |")
    return lines + [""]


def main(argv: Optional[list[str]] = None) -> int:
    here = Path(__file__).resolve()
    default_shared = None
    for parent in [Path.cwd(), *Path.cwd().parents, *here.parents]:
        if (parent.parent / "shared" / "corpus" / "obj").is_dir():
            default_shared = parent.parent / "shared"
            break
    ap = argparse.ArgumentParser(prog="python -m meshbench.bench", description=__doc__.split("\n\n")[0])
    ap.add_argument("--meshbench", help="the meshbench CLI binary (default: $MESHBENCH_BIN, $CARGO_TARGET_DIR/release/meshbench, PATH)")
    ap.add_argument("--shared", type=Path, default=default_shared, help="the shared folder with corpus/obj (default: ../shared when found)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--tokenizers", default="nautilus,bpt,amt,edgerunner")
    ap.add_argument("--out", type=Path, help="also write the Markdown report here")
    args = ap.parse_args(argv)
    cli = find_cli(args.meshbench)
    toks = [t for t in args.tokenizers.split(",") if t]
    lines = [
        "# meshbench Python package benchmark",
        "",
        f"`python -m meshbench.bench --repeats {args.repeats}`; Python {sys.version.split()[0]}, numpy {np.__version__}, "
        f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the start, CLI {cli or 'not found'}.",
        "",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        builtin_dir = Path(tmp) / "builtin"
        builtin_dir.mkdir()
        if cli is not None:
            subprocess.run([str(cli), "corpus", "builtin", "--out", str(builtin_dir)], check=True, stdout=subprocess.DEVNULL)
        else:
            for name, m in meshbench.builtin():
                with open(builtin_dir / f"{name}.obj", "w") as fh:
                    fh.writelines(f"v {x!r} {y!r} {z!r}\n" for x, y, z in m.vertices.tolist())
                    fh.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in m.faces.tolist())
        files = sorted(builtin_dir.glob("*.obj"))
        lines += bench_tokenize(cli, files, toks, args.repeats, "the builtin corpus")
        big = None
        if args.shared is not None and (args.shared / "corpus" / "obj").is_dir():
            shared_files = sorted((args.shared / "corpus" / "obj").glob("*.obj"))
            lines += bench_tokenize(cli, shared_files, toks, max(1, args.repeats // 2), f"the shared corpus ({args.shared})")
            sized = sorted(shared_files, key=lambda p: p.stat().st_size)
            big = [p for p in sized if 4000 <= len(meshbench.load(p).faces) <= 6000][:2] if sized else None
        if not big or len(big) < 2:
            by_size = sorted(files, key=lambda p: len(meshbench.load(p).faces))
            big = by_size[-2:]
        a, b = meshbench.load(big[0]), meshbench.load(big[1])
        lines += bench_distance(a, b, args.repeats * 4, 1024)
        lines += bench_check(a, big[0], args.repeats * 4)
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
