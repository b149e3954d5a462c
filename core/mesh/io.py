"""Minimal OBJ / OFF readers (vertices and polygon faces only), NumPy only."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def load_mesh(path) -> tuple[np.ndarray, list[list[int]]]:
    """Read an .obj or .off file: (vertices (M, 3) float, faces as lists of 0-based indices)."""
    path = Path(path)
    text = path.read_text(errors="replace")
    if path.suffix.lower() == ".off":
        tok = [ln.split("#")[0].split() for ln in text.splitlines()]
        tok = [t for t in tok if t]
        head = tok[0]
        if head[0].upper().endswith("OFF"):
            counts = head[1:] if len(head) > 1 else tok[1]
            body = tok[1:] if len(head) > 1 else tok[2:]
        else:
            counts, body = head, tok[1:]
        nv, nf = int(counts[0]), int(counts[1])
        V = np.array([[float(x) for x in t[:3]] for t in body[:nv]])
        faces = [[int(x) for x in t[1 : 1 + int(t[0])]] for t in body[nv : nv + nf]]
        return V, faces
    verts, faces = [], []
    for ln in text.splitlines():
        if ln.startswith("v "):
            verts.append([float(x) for x in ln.split()[1:4]])
        elif ln.startswith("f "):
            idx = [int(p.split("/")[0]) for p in ln.split()[1:]]
            faces.append([i - 1 if i > 0 else len(verts) + i for i in idx])
    return np.array(verts, dtype=np.float64), faces
