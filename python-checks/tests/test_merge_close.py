"""The fixtures meshbench's merge_close port is tested against (mesh/tests/merge_close_pymeshlab.rs)
still hold for the pinned PyMeshLab: re-run `meshing_merge_close_vertices` on every stored input and
compare with the stored output exactly."""

import json
from pathlib import Path

import numpy as np
import pytest

FIXTURE = Path(__file__).resolve().parents[2] / "mesh" / "tests" / "data" / "merge_close_pymeshlab.json"


def test_fixtures_match_fresh_pymeshlab():
    pml = pytest.importorskip("pymeshlab")
    data = json.loads(FIXTURE.read_text())
    assert len(data["cases"]) >= 15
    for case in data["cases"]:
        ms = pml.MeshSet()
        ms.add_mesh(pml.Mesh(vertex_matrix=np.asarray(case["vertices"], dtype=np.float64),
                             face_matrix=np.asarray(case["faces"], dtype=np.int32).reshape(-1, 3)))
        ms.meshing_merge_close_vertices(threshold=pml.PercentageValue(case["percentage"]))
        m = ms.current_mesh()
        assert m.vertex_matrix().tolist() == case["out_vertices"], case["name"]
        assert m.face_matrix().astype(int).tolist() == case["out_faces"], case["name"]
