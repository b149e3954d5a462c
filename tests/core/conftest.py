"""Fixtures for the core tests: the repository root on sys.path (``import core`` as a script
would), the shared real meshes, and procedural surfaces."""

from __future__ import annotations

import sys
from functools import lru_cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from core.mesh.io import load_mesh  # noqa: E402
from core.mesh.triangulation import triangulate  # noqa: E402


def meshes_dir() -> Path:
    for cand in (ROOT.parent / "shared" / "meshes", Path("/work/shared/meshes")):
        if cand.is_dir():
            return cand
    pytest.skip("shared meshes folder (../shared/meshes beside the checkout) not found")


@lru_cache(maxsize=None)
def _load(name: str):
    V, faces = load_mesh(meshes_dir() / name)
    return V, faces


@pytest.fixture
def shared_mesh():
    """shared_mesh(name) -> (vertices (M,3), faces as polygon lists) of ../shared/meshes/name."""
    return _load


def triangles(faces):
    return triangulate(faces)[0]


def mvc_reference(g):
    return core.mean_value(g)


def vid(n: int, i: int, j: int) -> int:
    """Index of grid vertex (row i, column j) of an n x n :func:`core.mesh.shapes.grid`."""
    return i * n + j
