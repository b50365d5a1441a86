"""Type stubs of the compiled extension ``meshbench._core`` (re-exported by ``meshbench``)."""

from __future__ import annotations

import os
from typing import Any, Iterable, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
PathLike = Union[str, "os.PathLike[str]"]
MeshLike = Union["Mesh", Tuple[ArrayLike, ArrayLike], Tuple[ArrayLike, ArrayLike, Any], PathLike]
GroundTruthLike = Union["Mesh", "PointCloud", Tuple[ArrayLike, ArrayLike], PathLike]
Protocol = Literal["reference", "common"]
SiMode = Literal["meshlab", "exact"]
Weld = Literal["exact", "none", "pymeshlab", "pymeshlab-compat"]
OnError = Literal["raise", "return"]

class MeshbenchError(ValueError):
    """A meshbench error: bad array, unreadable file, mesh a protocol rejects, bad option."""

class Mesh:
    """A triangle mesh exactly as loaded or given (nothing welded or removed)."""
    def __init__(self, vertices: ArrayLike, faces: ArrayLike) -> None: ...
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...
    @property
    def faces(self) -> npt.NDArray[np.int64]: ...
    @property
    def report(self) -> Optional[dict[str, Any]]: ...

class PointCloud:
    """A point set (a file with vertices but no faces)."""
    def __init__(self, points: ArrayLike) -> None: ...
    @property
    def points(self) -> npt.NDArray[np.float64]: ...
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...
    @property
    def faces(self) -> npt.NDArray[np.int64]: ...
    @property
    def report(self) -> Optional[dict[str, Any]]: ...

class Encoding:
    """One tokenized mesh (see ``tokenize``)."""
    tokenizer: str
    protocol: str
    levels: int
    n_faces: int
    n_faces_input: int
    n_tokens: int
    compression_ratio: Optional[float]
    compression_ratio_input: Optional[float]
    local_ratio: Optional[float]
    round_trip: bool
    over_limit: bool
    repo_ratio: Optional[float]
    @property
    def tokens(self) -> npt.NDArray[np.uint32]: ...
    @property
    def processed_vertices(self) -> npt.NDArray[np.int64]: ...
    @property
    def processed_faces(self) -> npt.NDArray[np.int64]: ...
    @property
    def occurrences(self) -> npt.NDArray[np.int64]: ...
    @property
    def reference_ids(self) -> npt.NDArray[np.int64]: ...
    @property
    def model_input_ids(self) -> Optional[npt.NDArray[np.int64]]: ...
    def to_json(self) -> dict[str, Any]: ...
    def __len__(self) -> int: ...

def load(path: PathLike) -> Union[Mesh, PointCloud]:
    """Load an obj/gltf/glb/ply/stl/npy file as stored; a file without faces gives a PointCloud."""

def builtin() -> list[tuple[str, Mesh]]:
    """The builtin procedural corpus as (name, Mesh) in corpus order."""

def tokenizers() -> list[str]:
    """Names of every registered tokenizer."""

def describe_tokenizers() -> list[tuple[str, str]]:
    """(name, one-line description) of every registered tokenizer."""

def tokenize(
    vertices: Union[ArrayLike, MeshLike],
    faces: Optional[ArrayLike] = None,
    tokenizer: str = "nautilus",
    protocol: Protocol = "reference",
    model_input: bool = False,
    fix_centre_u_quirk: bool = False,
) -> Encoding:
    """Tokenize one mesh; ``.tokens`` is the scheme's uint32 sequence without BOS/EOS."""

def tokenize_many(
    meshes: Iterable[MeshLike],
    tokenizer: str = "nautilus",
    protocol: Protocol = "reference",
    model_input: bool = False,
    fix_centre_u_quirk: bool = False,
    threads: Optional[int] = None,
    on_error: OnError = "raise",
) -> list[Union[Encoding, MeshbenchError]]:
    """``tokenize`` over many meshes in parallel (GIL released), results in input order."""

def detokenize(
    tokens: ArrayLike,
    tokenizer: str = "nautilus",
    protocol: Protocol = "reference",
    levels: Optional[int] = None,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], dict[str, Any]]:
    """Decode any token stream: (vertices in [-1, 1], faces, report with invalid-token counts)."""

def check(
    vertices: Union[ArrayLike, MeshLike],
    faces: Optional[ArrayLike] = None,
    si_mode: SiMode = "meshlab",
    weld: Weld = "exact",
    pairs: bool = False,
) -> dict[str, Any]:
    """Every defect check of ``meshbench check``; the keys of ``check --json``."""

def check_many(
    meshes: Iterable[MeshLike],
    si_mode: SiMode = "meshlab",
    weld: Weld = "exact",
    pairs: bool = False,
    threads: Optional[int] = None,
    on_error: OnError = "raise",
) -> list[Union[dict[str, Any], MeshbenchError]]:
    """``check`` over many meshes in parallel (GIL released), results in input order."""

def self_intersecting_faces(
    vertices: Union[ArrayLike, MeshLike],
    faces: Optional[ArrayLike] = None,
    si_mode: SiMode = "meshlab",
    weld: Weld = "exact",
) -> npt.NDArray[np.int64]:
    """Ids of the faces that intersect another face (ascending)."""

def sample_surface(
    vertices: Union[ArrayLike, MeshLike],
    faces: Optional[ArrayLike] = None,
    n: int = 1024,
    seed: int = 0,
    norm: Optional[float] = None,
) -> npt.NDArray[np.float64]:
    """n area-uniform surface samples, deterministic in seed; (n, 3)."""

def chamfer_hausdorff(a: ArrayLike, b: ArrayLike) -> tuple[float, float, float, float]:
    """(cd, hd, cd_a_to_b, cd_b_to_a) of two point sets (unsquared L2, CD = sum of the means)."""

def evaluate(
    gt: GroundTruthLike,
    pred: MeshLike,
    samples: int = 1024,
    seed: int = 0,
    stem: Optional[str] = None,
    repeats: int = 1,
    norm: Optional[float] = 0.95,
    si_mode: SiMode = "meshlab",
    tau: float = 0.05,
    missing_threshold: float = 0.02,
    gt_samples: Union[int, Literal["all"], None] = None,
    norm_frame: Literal["each", "gt"] = "each",
    align: Literal["none", "search"] = "none",
    weld: Weld = "exact",
) -> dict[str, Any]:
    """One pair scored with the ``meshbench eval`` protocol: the figures of its row."""

def evaluate_many(
    pairs: Iterable[tuple[GroundTruthLike, MeshLike]],
    samples: int = 1024,
    seed: int = 0,
    stems: Optional[Sequence[str]] = None,
    repeats: int = 1,
    norm: Optional[float] = 0.95,
    si_mode: SiMode = "meshlab",
    tau: float = 0.05,
    missing_threshold: float = 0.02,
    gt_samples: Union[int, Literal["all"], None] = None,
    norm_frame: Literal["each", "gt"] = "each",
    align: Literal["none", "search"] = "none",
    weld: Weld = "exact",
    threads: Optional[int] = None,
    on_error: OnError = "raise",
) -> list[Union[dict[str, Any], MeshbenchError]]:
    """``evaluate`` over many pairs in parallel (GIL released), rows in input order."""
