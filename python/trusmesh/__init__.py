"""trusmesh: watertight prostate surfaces from partial 3D contours (V-Spring).

The same libraries as the ``trusmesh`` command line, from Python and numpy.
Every point is world LPS mm. See docs/python.md.

    import trusmesh
    s = trusmesh.read_session("case.json")
    f = trusmesh.fit(s)                     # as `trusmesh fit case.json`
    f.vertices, f.quads, f.report["converged"]
"""
from ._trusmesh import (  # noqa: F401
    HAND_DRAWN_UNCERTAINTY_MM,
    Contour,
    Fit,
    Session,
    check,
    evaluate,
    fit,
    read_markups,
    read_mesh,
    read_session,
    write_mesh,
)

__all__ = [
    "HAND_DRAWN_UNCERTAINTY_MM",
    "Contour",
    "Fit",
    "Session",
    "check",
    "evaluate",
    "fit",
    "read_markups",
    "read_mesh",
    "read_session",
    "write_mesh",
]
