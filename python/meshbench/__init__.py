"""meshbench from Python: the harness's tokenizers, defect checks and eval metrics as a library.

numpy in, numpy out: vertices are float64 (V, 3) (float32 accepted and converted), faces are
integer (F, 3) of any integer dtype (checked: shape, range, finiteness). Every error is a
``meshbench.MeshbenchError`` (a ``ValueError``) with the message the ``meshbench`` CLI prints.
The batch forms (``tokenize_many``, ``check_many``, ``evaluate_many``) release the GIL, run on a
local pool of ``threads`` workers and return lists in input order, identical for any thread count.

>>> import meshbench
>>> mesh = meshbench.load("chair.obj")
>>> enc = meshbench.tokenize(mesh.vertices, mesh.faces, tokenizer="nautilus")
>>> enc.tokens[:8], enc.compression_ratio
"""

from ._core import (
    Encoding,
    Mesh,
    MeshbenchError,
    PointCloud,
    __version__,
    builtin,
    chamfer_hausdorff,
    check,
    check_many,
    describe_tokenizers,
    detokenize,
    evaluate,
    evaluate_many,
    load,
    sample_surface,
    self_intersecting_faces,
    tokenize,
    tokenize_many,
    tokenizers,
)

__all__ = [
    "Encoding",
    "Mesh",
    "MeshbenchError",
    "PointCloud",
    "__version__",
    "builtin",
    "chamfer_hausdorff",
    "check",
    "check_many",
    "describe_tokenizers",
    "detokenize",
    "evaluate",
    "evaluate_many",
    "load",
    "sample_surface",
    "self_intersecting_faces",
    "tokenize",
    "tokenize_many",
    "tokenizers",
]
