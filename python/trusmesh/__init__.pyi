"""Type stubs for trusmesh (docs/python.md). Every point is world LPS mm."""
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

HAND_DRAWN_UNCERTAINTY_MM: float

ArrayN3 = npt.ArrayLike  # (N, 3) world LPS mm

class Contour:
    """One drawn contour: a polyline, open (partial) or closed."""
    points: npt.NDArray[np.float64]  # (N, 3), a copy
    closed: bool
    id: int
    uncertainty: Optional[float]  # sigma, mm; None: the session's / estimated
    plane: Optional[Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]  # (origin, normal)
    def __init__(self, points: ArrayN3, *, closed: bool = ..., id: int = ..., uncertainty: Optional[float] = ...,
                 plane: Optional[Tuple[ArrayN3, ArrayN3]] = ...) -> None: ...

class Session:
    """A contour session (trusmesh.session v1); unknown fields are kept on write."""
    contours: list[Contour]
    uncertainty: Optional[float]
    def __init__(self) -> None: ...
    def write(self, path: str) -> None: ...

class Fit:
    """A fitted surface and the report `trusmesh fit --report` writes."""
    vertices: npt.NDArray[np.float64]  # (V, 3)
    quads: npt.NDArray[np.int32]       # (F, 4)
    triangles: npt.NDArray[np.int32]   # (2F, 3)
    report: dict[str, Any]

def fit(contours: Union[Session, Sequence[Union[ArrayN3, Contour]]], *, uncertainty: Optional[float] = ...,
        resolution: Optional[int] = ..., levels: Optional[int] = ..., prior: Optional[str] = ...,
        prior_weight: Optional[float] = ..., normal_spring: Optional[float] = ...,
        tangential_spring: Optional[float] = ..., external_spring: Optional[float] = ...,
        robust: Optional[bool] = ...) -> Fit:
    """Fits the V-Spring surface as `trusmesh fit` does; ValueError on bad input (the CLI's message)."""
def read_session(path: str) -> Session: ...
def read_markups(path: str) -> Session: ...
def check(vertices: ArrayN3, faces: npt.ArrayLike) -> dict[str, Any]:
    """`trusmesh check --json`'s fields: watertight, euler, self_intersections, volume_ml, ..."""
def evaluate(fit_or_vertices: Union[Fit, ArrayN3], faces: Optional[npt.ArrayLike] = ..., *,
             truth: Union[str, Tuple[ArrayN3, npt.ArrayLike]], voxel: float = ...) -> dict[str, Any]:
    """`trusmesh eval --json`'s fields: mean_mm, hausdorff_mm, p25..p95_mm, dice, volumes."""
def write_mesh(path: str, vertices: ArrayN3, faces: npt.ArrayLike) -> None: ...
def read_mesh(path: str) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]: ...
