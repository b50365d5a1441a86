"""The package's own contract: arrays in and out, errors, round trips, batch == single forms,
thread-count independence, docstrings."""

from __future__ import annotations


import numpy as np
import pytest

import meshbench

OCTA_V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64)
OCTA_F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])


def test_every_registered_tokenizer_is_listed_and_described():
    names = meshbench.tokenizers()
    assert {"naive", "amt", "edgerunner", "nautilus", "nautilus-release", "bpt"} <= set(names)
    assert [n for n, _ in meshbench.describe_tokenizers()] == names


def test_tokenize_returns_numpy_and_the_listed_attributes():
    enc = meshbench.tokenize(OCTA_V, OCTA_F)
    assert enc.tokens.dtype == np.uint32 and enc.tokens.ndim == 1 and len(enc) == enc.n_tokens == len(enc.tokens)
    assert enc.n_faces == enc.n_faces_input == 8
    assert enc.compression_ratio == pytest.approx(len(enc.tokens) / (9 * enc.n_faces))
    assert enc.compression_ratio_input == pytest.approx(len(enc.tokens) / 72)
    assert 0 < enc.local_ratio <= 1
    assert enc.processed_vertices.shape == (6, 3) and enc.processed_vertices.dtype == np.int64
    assert enc.processed_faces.shape == (8, 3)
    assert enc.round_trip and enc.levels == 128
    assert not enc.tokens.flags.writeable
    np.testing.assert_array_equal(enc.reference_ids, enc.tokens.astype(np.int64))
    assert enc.model_input_ids is None
    mi = meshbench.tokenize(OCTA_V, OCTA_F, model_input=True).model_input_ids
    assert mi is not None and mi.dtype == np.int64


@pytest.mark.parametrize("vdtype", [np.float64, np.float32, np.int32])
@pytest.mark.parametrize("fdtype", [np.int8, np.uint8, np.int16, np.uint16, np.int32, np.uint32, np.int64, np.uint64])
def test_any_integer_face_dtype_and_float32_vertices_give_the_same_tokens(vdtype, fdtype):
    want = meshbench.tokenize(OCTA_V, OCTA_F).tokens
    got = meshbench.tokenize(OCTA_V.astype(vdtype), OCTA_F.astype(fdtype)).tokens
    np.testing.assert_array_equal(got, want)


def test_lists_mesh_objects_and_paths_are_accepted(tmp_path):
    p = tmp_path / "octa.obj"
    p.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in OCTA_V) + "".join(f"f {a+1} {b+1} {c+1}\n" for a, b, c in OCTA_F))
    want = meshbench.tokenize(OCTA_V, OCTA_F).tokens
    np.testing.assert_array_equal(meshbench.tokenize(OCTA_V.tolist(), OCTA_F.tolist()).tokens, want)
    np.testing.assert_array_equal(meshbench.tokenize(meshbench.Mesh(OCTA_V, OCTA_F)).tokens, want)
    np.testing.assert_array_equal(meshbench.tokenize(str(p)).tokens, want)
    np.testing.assert_array_equal(meshbench.tokenize(p).tokens, want)
    m = meshbench.load(p)
    assert isinstance(m, meshbench.Mesh)
    np.testing.assert_array_equal(m.vertices, OCTA_V)
    np.testing.assert_array_equal(m.faces, OCTA_F)
    assert m.report["format"] == "obj" and m.report["triangles"] == 8


def test_point_files_load_as_point_clouds(tmp_path):
    p = tmp_path / "pts.ply"
    p.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n")
    pc = meshbench.load(p)
    assert isinstance(pc, meshbench.PointCloud)
    assert pc.points.shape == (3, 3) and pc.faces.shape == (0, 3)
    with pytest.raises(ValueError, match="point"):
        meshbench.check(pc)


BAD = [
    ("wrong vertex shape", np.zeros((4, 2)), OCTA_F[:1], "shape"),
    ("1-D vertices", np.zeros(12), OCTA_F[:1], "shape"),
    ("NaN", np.array([[0, 0, 0], [1, 0, 0], [0, np.nan, 0]]), [[0, 1, 2]], "non-finite"),
    ("inf", np.array([[0, 0, 0], [1, 0, 0], [0, np.inf, 0]]), [[0, 1, 2]], "non-finite"),
    ("negative index", OCTA_V, [[0, 1, -1]], "negative"),
    ("out of range", OCTA_V, [[0, 1, 6]], "references vertex 6"),
    ("huge unsigned", OCTA_V, np.array([[0, 1, 2**63]], dtype=np.uint64), "references vertex"),
    ("empty vertices", np.zeros((0, 3)), OCTA_F, "empty"),
    ("empty faces", OCTA_V, np.zeros((0, 3), dtype=np.int64), "empty"),
    ("empty face list", OCTA_V, [], "empty"),
    ("float faces", OCTA_V, OCTA_F.astype(np.float64), "integer"),
    ("wrong face shape", OCTA_V, np.zeros((3, 4), dtype=np.int64), "shape"),
    ("ragged", [[0, 0, 0], [1, 0]], [[0, 1, 2]], "array"),
    ("string vertices", np.array([["a", "b", "c"]]), [[0, 0, 0]], "dtype"),
]


@pytest.mark.parametrize("name,v,f,reason", BAD, ids=[b[0] for b in BAD])
@pytest.mark.parametrize("fn", ["tokenize", "check", "sample_surface", "self_intersecting_faces", "Mesh"])
def test_bad_arrays_raise_value_error_with_the_reason(fn, name, v, f, reason):
    with pytest.raises(ValueError, match=reason) as e:
        getattr(meshbench, fn)(v, f)
    assert isinstance(e.value, meshbench.MeshbenchError)


def test_errors_carry_the_cli_messages(tmp_path):
    with pytest.raises(ValueError, match=r"unknown tokenizer \"nope\"; registered: naive"):
        meshbench.tokenize(OCTA_V, OCTA_F, tokenizer="nope")
    with pytest.raises(ValueError, match="unknown protocol"):
        meshbench.tokenize(OCTA_V, OCTA_F, protocol="other")
    with pytest.raises(ValueError, match="unknown self-intersection mode"):
        meshbench.check(OCTA_V, OCTA_F, si_mode="fast")
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(ValueError, match=r"bad\.obj: line 4: vertex index 9 out of range"):
        meshbench.load(bad)
    with pytest.raises(ValueError, match="unsupported file extension"):
        meshbench.load(tmp_path / "x.fbx")
    # a mesh the preprocessing rejects: every vertex in one point
    with pytest.raises(ValueError, match="reference preprocessing: mesh bounding box is a single point"):
        meshbench.tokenize(np.zeros((3, 3)), [[0, 1, 2]])


def test_round_trip_through_detokenize_for_every_tokenizer_and_protocol():
    for name in meshbench.tokenizers():
        for protocol in ["reference", "common"]:
            enc = meshbench.tokenize(OCTA_V, OCTA_F, tokenizer=name, protocol=protocol)
            v, f, report = meshbench.detokenize(enc.tokens, tokenizer=name, protocol=protocol)
            assert report["invalid_tokens"] == 0 and report["faces"] == enc.n_faces, (name, protocol, report)
            assert report["levels"] == enc.levels
            # decoded corners are the bin centres of the encoded grid points
            grid = np.clip(np.floor((v + 1) / 2 * enc.levels), 0, enc.levels - 1).astype(np.int64)
            got = sorted(tuple(sorted(map(tuple, grid[t]))) for t in f)
            want = sorted(tuple(sorted(map(tuple, enc.processed_vertices[t]))) for t in enc.processed_faces)
            assert got == want, (name, protocol)


def test_detokenize_counts_invalid_tokens_and_non_u32_entries():
    enc = meshbench.tokenize(OCTA_V, OCTA_F)
    stream = list(map(int, enc.tokens)) + [999_999, -1, 2**40]
    _, f, report = meshbench.detokenize(stream, tokenizer="nautilus")
    assert report["non_u32_entries"] == 2
    assert report["invalid_tokens"] >= 3
    assert report["faces"] == 8 and len(f) == 8
    _, f, report = meshbench.detokenize(np.zeros(0, dtype=np.int64))
    assert report["faces"] == 0 and f.shape == (0, 3)
    with pytest.raises(ValueError, match="1-D"):
        meshbench.detokenize(np.zeros((2, 2), dtype=np.int64))


def test_check_and_self_intersecting_faces_agree():
    r = meshbench.check(OCTA_V, OCTA_F)
    assert (r["boundary_edges"], r["components"], r["genus"], r["two_manifold"], r["weld"]) == (0, 1, 0, True, "exact")
    # two crossing triangles
    v = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0.5, 0.5, -1], [0.5, 0.5, 1], [3, 3, 0]], dtype=float)
    f = np.array([[0, 1, 2], [3, 4, 5]])
    r = meshbench.check(v, f, pairs=True)
    ids = meshbench.self_intersecting_faces(v, f)
    assert r["self_intersecting_faces"] == len(ids) == 2
    np.testing.assert_array_equal(ids, [0, 1])
    assert r["self_intersecting_pairs"] == [[0, 1]]
    assert "self_intersecting_pairs" not in meshbench.check(v, f)
    # pymeshlab preparation drops a repeated-index face: ids stay in the input numbering
    f2 = np.array([[0, 0, 1], [0, 1, 2], [3, 4, 5]])
    np.testing.assert_array_equal(meshbench.self_intersecting_faces(v, f2, weld="pymeshlab-compat"), [1, 2])
    assert meshbench.check(v, f2, weld="pymeshlab-compat")["faces_dropped_repeated_index"] == 1


def test_sampling_and_distances():
    a = meshbench.sample_surface(OCTA_V, OCTA_F, n=500, seed=3)
    assert a.shape == (500, 3) and a.dtype == np.float64
    np.testing.assert_array_equal(a, meshbench.sample_surface(OCTA_V, OCTA_F, n=500, seed=3))
    assert not np.array_equal(a, meshbench.sample_surface(OCTA_V, OCTA_F, n=500, seed=4))
    # every sample lies on the octahedron |x|+|y|+|z| = 1
    np.testing.assert_allclose(np.abs(a).sum(axis=1), 1.0, atol=1e-12)
    assert np.abs(meshbench.sample_surface(OCTA_V * 5, OCTA_F, n=100, norm=0.95)).max() <= 0.95 + 1e-12
    b = a + np.array([0.1, 0, 0])
    cd, hd, ab, ba = meshbench.chamfer_hausdorff(a, b)
    # brute force
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    assert ab == pytest.approx(d.min(axis=1).mean(), rel=1e-12) and ba == pytest.approx(d.min(axis=0).mean(), rel=1e-12)
    assert cd == pytest.approx(ab + ba) and hd == pytest.approx(max(d.min(axis=1).max(), d.min(axis=0).max()), rel=1e-12)
    with pytest.raises(ValueError, match="empty"):
        meshbench.chamfer_hausdorff(np.zeros((0, 3)), b)


def test_evaluate_a_perfect_and_a_broken_prediction():
    gt = meshbench.Mesh(OCTA_V, OCTA_F)
    good = meshbench.evaluate(gt, (OCTA_V * 2, OCTA_F), seed=1)
    assert good["manifold"] and not good["missing_part"] and good["pred_faces"] == 8
    assert good["cd"] == pytest.approx(good["noise_cd"], rel=0.5)
    holed = meshbench.evaluate(gt, (OCTA_V, OCTA_F[:6]), seed=1)
    assert holed["has_holes"] and not holed["manifold"] and holed["boundary_edges"] > 0
    dec = meshbench.detokenize(meshbench.tokenize(gt).tokens)
    row = meshbench.evaluate(gt, dec)
    assert row["invalid_tokens"] == 0
    assert meshbench.evaluate(gt, (OCTA_V, OCTA_F), stem="a")["seed"] != meshbench.evaluate(gt, (OCTA_V, OCTA_F), stem="b")["seed"]
    cloud = meshbench.PointCloud(OCTA_V)
    assert meshbench.evaluate(cloud, gt)["gt_kind"] == "points"
    with pytest.raises(ValueError, match="tau must be positive"):
        meshbench.evaluate(gt, gt, tau=0)


def corpus():
    return meshbench.builtin()[::4]


def test_batch_forms_equal_single_forms_for_any_thread_count():
    meshes = [m for _, m in corpus()]
    single_tok = [meshbench.tokenize(m, tokenizer="bpt").tokens for m in meshes]
    single_chk = [meshbench.check(m) for m in meshes]
    pairs = [(meshes[i], meshes[(i + 1) % len(meshes)]) for i in range(len(meshes))]
    stems = [f"s{i}" for i in range(len(pairs))]
    single_ev = [meshbench.evaluate(g, p, stem=s, samples=256) for (g, p), s in zip(pairs, stems)]
    for threads in [1, 2, 3]:
        many = meshbench.tokenize_many(meshes, tokenizer="bpt", threads=threads)
        assert [e.tokenizer for e in many] == ["bpt"] * len(meshes)
        for a, b in zip(many, single_tok):
            np.testing.assert_array_equal(a.tokens, b)
        assert meshbench.check_many(meshes, threads=threads) == single_chk
        assert meshbench.evaluate_many(pairs, stems=stems, samples=256, threads=threads) == single_ev


def test_batches_go_on_past_bad_items(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nf 1 2 3\n")
    items = [meshbench.Mesh(OCTA_V, OCTA_F), str(bad), (OCTA_V, OCTA_F)]
    with pytest.raises(ValueError, match=r"item 1: .*bad\.obj"):
        meshbench.tokenize_many(items)
    out = meshbench.tokenize_many(items, on_error="return", threads=2)
    assert isinstance(out[1], meshbench.MeshbenchError) and "bad.obj" in str(out[1])
    np.testing.assert_array_equal(out[0].tokens, out[2].tokens)
    chk = meshbench.check_many(items, on_error="return")
    assert isinstance(chk[1], ValueError) and chk[0] == chk[2]
    with pytest.raises(ValueError, match="threads must be at least 1"):
        meshbench.check_many(items, threads=0)


def test_docstrings_and_help_say_what_the_tokens_are():
    for name in meshbench.__all__:
        if name.startswith("__"):
            continue
        obj = getattr(meshbench, name)
        assert obj.__doc__ and len(obj.__doc__) > 20, name
    doc = meshbench.tokenize.__doc__
    assert "token sequence" in doc and "BOS/EOS" in doc and "Nautilus" in doc
    assert "tokenizer=" in (meshbench.tokenize.__text_signature__ or "")


def test_the_package_ships_type_stubs():
    from importlib import resources

    files = {p.name for p in resources.files("meshbench").iterdir()}
    assert {"py.typed", "_core.pyi", "__init__.py"} <= files
