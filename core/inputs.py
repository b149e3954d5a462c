"""Checks of what callers pass in: vertices, faces, corners and scalar arguments.

Every malformed argument gets :class:`~core.errors.MeshError` or :class:`~core.errors.PolygonError`
naming the argument and what is wrong with it; nothing is rounded, truncated or flattened
silently. Integer-valued float arrays are accepted as indices.
"""

from __future__ import annotations

import numbers
import operator
from typing import Callable

import numpy as np

from .errors import MeshError, PolygonError, SurfaceCoordsError, format_vertices

#: a progress callback: called with the fraction done (0..1), or None for none
Progress = Callable[[float], None] | None


def _integral(a: np.ndarray, what: str, err) -> np.ndarray:
    """A numeric array of indices as int64: integers, or floats that are whole numbers; anything
    else (fractions, NaN, strings, booleans, complex, objects that are not integers) is refused
    with ``err`` naming ``what``."""
    kind = a.dtype.kind
    if kind in "iu":
        if kind == "u" and a.size and a.max() > np.iinfo(np.int64).max:
            raise err(f"{what} holds an index too large to be a vertex index ({int(a.max())})")
        return a.astype(np.int64, copy=False)
    if kind == "f":
        bad = ~np.isfinite(a) | (a != np.rint(a))
        if bad.any():
            k = np.flatnonzero(bad.ravel())
            raise err(
                f"{what} must be whole vertex indices; {len(k)} entries are not (the first, at flat "
                f"position {int(k[0])}, is {a.ravel()[k[0]]!r}); nothing is rounded for you"
            )
        if a.size and np.abs(a).max() >= 2.0**62:
            raise err(f"{what} holds an index too large to be a vertex index ({np.abs(a).max():g})")
        return a.astype(np.int64)
    if kind == "O":
        flat = a.ravel()
        for i, x in enumerate(flat):
            if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Integral):
                raise err(
                    f"{what} must be vertex indices (integers); entry {i} is {x!r} ({type(x).__name__})"
                )
        big = [int(x) for x in flat if not -(2**62) < int(x) < 2**62]
        if big:
            raise err(f"{what} holds an index too large to be a vertex index ({big[0]})")
        return np.array([int(x) for x in flat], dtype=np.int64).reshape(a.shape)
    name = {
        "b": "booleans",
        "U": "strings",
        "S": "bytes",
        "c": "complex numbers",
        "V": "records",
        "M": "dates",
        "m": "time deltas",
    }.get(kind, a.dtype.name)
    raise err(f"{what} must be vertex indices (integers), got {name}")


def as_array(x, what: str, err) -> np.ndarray:
    """np.asarray that turns NumPy's own complaints (ragged, overflow, unconvertible) into ``err``."""
    if isinstance(x, (str, bytes)):
        raise err(f"{what} must be vertex indices, got a string ({x[:40]!r})")
    try:
        return np.asarray(x)
    except OverflowError:
        raise err(f"{what} holds an index too large to be a vertex index") from None
    except (TypeError, ValueError) as e:
        raise err(f"{what} must be vertex indices: {e}") from None


def parse_faces(faces, n_vertices: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Faces -> (flat (S,) int64 vertex indices, sizes (T,) int64), checked: a (T, k) array or a
    list of polygons, whole indices in 0..n_vertices-1 (when given), k >= 3. Raises
    :class:`MeshError` naming what is wrong and where."""
    if faces is None:
        raise MeshError(
            "faces is None; pass a (T, 3) integer array or a list of polygons (lists of vertex indices)"
        )
    if isinstance(faces, np.ndarray) and faces.dtype != object:
        arr = faces
    else:
        if isinstance(faces, (str, bytes)) or not hasattr(faces, "__len__"):
            raise MeshError(
                f"faces must be a (T, 3) integer array or a list of polygons, got {type(faces).__name__}"
            )
        arr = None
        lens = []
        for i, p in enumerate(faces):
            if isinstance(p, (str, bytes)) or not hasattr(p, "__len__"):
                raise MeshError(
                    f"face {i} is {p!r}, not a list of vertex indices; faces must be a (T, 3) array "
                    "or a list of polygons (a flat list of indices needs reshaping to (-1, 3))"
                )
            lens.append(len(p))
        sizes = np.asarray(lens, dtype=np.int64)
        if len(sizes) and (sizes == sizes[0]).all():
            arr = as_array(faces, "faces", MeshError)
            if arr.ndim != 2:
                arr = None
        if arr is None:
            flat = as_array([i for p in faces for i in p], "faces", MeshError)
            if flat.ndim != 1:
                raise MeshError("faces must hold vertex indices (numbers), found nested lists inside a face")
            flat = _integral(flat, "faces", MeshError)
            return _check_faces(flat, sizes, n_vertices)
    if arr.ndim != 2:
        raise MeshError(
            f"faces must have shape (T, k) (k >= 3 vertices per face) or be a list of polygons, got "
            f"an array of shape {arr.shape}"
            + ("; reshape a flat index list with .reshape(-1, 3)" if arr.ndim == 1 else "")
        )
    flat = _integral(arr, "faces", MeshError).reshape(-1)
    return _check_faces(flat, np.full(arr.shape[0], arr.shape[1], dtype=np.int64), n_vertices)


def _check_faces(flat, sizes, n_vertices):
    if len(sizes) and sizes.min() < 3:
        bad = int(np.argmin(sizes))
        raise MeshError(f"face {bad} has {int(sizes[bad])} vertices; every face needs at least 3")
    if n_vertices is not None and len(flat) and (flat.min() < 0 or flat.max() >= n_vertices):
        face = np.repeat(np.arange(len(sizes)), sizes)
        k = np.flatnonzero((flat < 0) | (flat >= n_vertices))
        raise MeshError(
            f"faces refer to vertex indices outside 0..{n_vertices - 1}: face {int(face[k[0]])} uses "
            f"{int(flat[k[0]])} ({len(np.unique(face[k]))} such faces)"
        )
    return flat, sizes


def as_vertices(vertices) -> np.ndarray:
    """(M, 3) real coordinates -> float64 array (NaN/Inf are left to the region's validation, which
    only refuses them near the polygon)."""
    if vertices is None:
        raise MeshError("vertices is None; pass an (M, 3) array of coordinates")
    if isinstance(vertices, (str, bytes)):
        raise MeshError("vertices must be an (M, 3) array of numbers, got a string")
    try:
        a = np.asarray(vertices)
    except (TypeError, ValueError, OverflowError) as e:
        raise MeshError(f"vertices must be an (M, 3) array of numbers: {e}") from None
    if a.dtype.kind == "O":
        flat = a.ravel()
        for i, x in enumerate(flat):
            if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
                raise MeshError(f"vertices must be numbers; entry {i} is {x!r} ({type(x).__name__})")
        a = a.astype(np.float64)
    elif a.dtype.kind not in "iuf":
        name = {"b": "booleans", "U": "strings", "S": "bytes", "c": "complex numbers"}.get(
            a.dtype.kind, a.dtype.name
        )
        raise MeshError(f"vertices must be an (M, 3) array of real numbers, got {name}")
    if a.ndim != 2 or a.shape[1] != 3:
        raise MeshError(f"vertices must have shape (M, 3), got {a.shape}")
    return a.astype(np.float64, copy=False)


def as_corner_list(corners, n_vertices: int) -> np.ndarray:
    """Corners -> (n,) int64 distinct vertex indices in 0..n_vertices-1, n >= 3; a 1-D sequence of
    whole numbers (no strings, booleans, fractions, nested lists)."""
    if corners is None:
        raise PolygonError("corners is None; pass a sequence of 3 or more vertex indices in polygon order")
    a = as_array(corners, "corners", PolygonError)
    if a.ndim != 1:
        raise PolygonError(
            f"corners must be a 1-D sequence of vertex indices in polygon order, got shape {a.shape}"
            + (" (one polygon per call: pass each row separately)" if a.ndim == 2 else "")
        )
    c = _integral(a, "corners", PolygonError)
    if len(c) < 3:
        raise PolygonError(f"a polygon needs at least 3 corners, got {len(c)}; select 3 or more vertices")
    if (c < 0).any() or (c >= n_vertices).any():
        bad = c[(c < 0) | (c >= n_vertices)]
        raise PolygonError(
            f"corner indices out of range (mesh has {n_vertices} vertices): {format_vertices(bad)}"
        )
    u, cnt = np.unique(c, return_counts=True)
    if (cnt > 1).any():
        raise PolygonError(
            f"corner vertices repeated: {format_vertices(u[cnt > 1])}; each corner must be a distinct vertex"
        )
    return c


def as_index_array(x, what: str, err=PolygonError) -> np.ndarray:
    """An array of whole vertex indices (integers, or floats that are whole numbers) as int64, its
    shape kept; fractions, NaN, strings and booleans are refused naming ``what``."""
    return _integral(as_array(x, what, err), what, err)


def _whole(x, err, not_integer, not_whole) -> int:
    """``x`` as an int: an integer, or a float that is a whole number; else ``err`` with the message
    ``not_integer(shown)`` (bools, strings, other types) or ``not_whole(shown)`` (fractions, NaN)."""
    if isinstance(x, (bool, np.bool_, str, bytes)):
        raise err(not_integer(repr(x)))
    if isinstance(x, (float, np.floating)):
        if not (np.isfinite(x) and x == int(x)):
            raise err(not_whole(repr(x)))
        x = int(x)
    try:
        return operator.index(x)
    except TypeError:
        raise err(not_integer(type(x).__name__)) from None


def as_index(x, n: int, what: str, err=PolygonError) -> int:
    """One vertex index (an integer, or a whole float) in 0..n-1."""
    i = _whole(
        x,
        err,
        lambda got: f"{what} must be a vertex index (an integer), got {got}",
        lambda got: f"{what} must be a whole vertex index, got {got}",
    )
    if not 0 <= i < n:
        raise err(f"{what} {i} is out of range (mesh has {n} vertices)")
    return int(i)


def as_count(x, what: str, minimum: int, err=PolygonError, maximum: int | None = None) -> int:
    """A whole number in minimum..maximum (an integer, or a whole float; no maximum when None)."""
    valid = (
        f"a whole number >= {minimum}" if maximum is None else f"a whole number from {minimum} to {maximum}"
    )
    i = _whole(
        x,
        err,
        lambda got: f"{what} must be {valid} (got {got})",
        lambda got: f"{what} must be {valid} (got {got})",
    )
    if i < minimum or (maximum is not None and i > maximum):
        raise err(f"{what} must be {valid} (got {i})")
    return int(i)


def _real(x, what: str, valid: str, err) -> float:
    """``x`` as a float when it is one real number (not a bool, string, array or complex)."""
    if isinstance(x, (bool, np.bool_, str, bytes)) or not isinstance(x, numbers.Real):
        raise err(f"{what} must be {valid} (got {x!r})")
    return float(x)


def as_length(x, what: str, err=PolygonError, allow_zero: bool = False) -> float:
    """A finite real number > 0 (>= 0 with ``allow_zero``): a length in the mesh's unit."""
    valid = "a finite number " + (">= 0" if allow_zero else "> 0")
    v = _real(x, what, valid, err)
    if not np.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise err(f"{what} must be {valid} (got {v:.6g})")
    return v


#: rotations beyond this many turns are reduced modulo 2 pi: an angle of 1e12 rad holds no
#: direction to 1e-4 rad (its float spacing), and steps of a few 1e-7 rad would vanish in it
TURN = 2.0 * np.pi


def as_angle(x, what: str, err=PolygonError) -> float:
    """A finite real number of radians, reduced into [-pi, pi] when it lies beyond one turn (the
    same direction; angles within one turn are returned as given)."""
    v = _real(x, what, "a finite number of radians", err)
    if not np.isfinite(v):
        raise err(f"{what} must be a finite number of radians (got {v:.6g})")
    return float(reduce_angles(v)) if abs(v) > TURN else v


def reduce_angles(a):
    """Angles (radians, finite) minus whole turns, into [-pi, pi] (the remainder is exact: no
    rounding of the large angle first)."""
    r = np.fmod(a, TURN)
    return r - TURN * np.round(r / TURN)


def as_vector(x, size: int, what: str, err=PolygonError) -> np.ndarray:
    """``size`` finite real numbers (a position, an offset, a direction) as a float64 array."""
    valid = f"{size} finite numbers"
    if isinstance(x, (str, bytes)):
        raise err(f"{what} must be {valid} (got {x!r})")
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise err(f"{what} must be {valid} (got {x!r})") from None
    if a.shape != (size,) or not np.isfinite(a).all():
        got = tuple(float(v) for v in a.ravel()) if a.size <= 8 else f"shape {a.shape}"
        raise err(f"{what} must be {valid} (got {got})")
    return a


def as_choice(x, choices, what: str) -> str:
    """One of the strings ``choices``."""
    if not isinstance(x, str) or x not in choices:
        raise SurfaceCoordsError(f"unknown {what} {x!r}; choose one of {tuple(choices)}")
    return x
