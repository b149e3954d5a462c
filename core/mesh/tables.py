"""Triangle meshes: triangulation, local regions, validation and per-corner tables.

A *corner* of a triangle mesh is a pair (triangle t, position k in 0..2); corner c = 3 t + k sits
at vertex ``F[t, k]`` and its two other vertices are ``a = F[t, (k+1)%3]`` (next, counter-clockwise)
and ``b = F[t, (k+2)%3]``. Every per-vertex construction here (normals, one-ring unfolding,
exp-map candidates) is written over corners so that it is vectorised over the whole mesh.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import MeshError, format_vertices

# pygeodesic asserts (compiled out: undefined behaviour) below these; we refuse earlier.
MIN_ANGLE = 1e-5  # radians
MIN_EDGE_REL = 1e-12  # relative to the region's size
FAR_OFF = 1e4  # a vertex whose every edge is this many typical edges long is a stray


def connected_components(n_vertices: int, edges: np.ndarray) -> np.ndarray:
    """(M,) component label (the smallest vertex index in it) of every vertex of the graph with
    the given (E, 2) edges; isolated vertices label themselves. Label propagation with pointer
    jumping, vectorised."""
    label = np.arange(n_vertices)
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    if len(e) == 0:
        return label
    while True:
        lo = np.minimum(label[e[:, 0]], label[e[:, 1]])
        new = label.copy()
        np.minimum.at(new, e[:, 0], lo)
        np.minimum.at(new, e[:, 1], lo)
        np.minimum.at(new, label, new)  # hook the old roots too
        while True:  # compress: follow labels to their roots
            nxt = new[new]
            if np.array_equal(nxt, new):
                break
            new = nxt
        if np.array_equal(new, label):
            return label
        label = new


def face_edges(faces: np.ndarray) -> np.ndarray:
    """(3T, 2) the directed edges of every triangle."""
    return np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])


@dataclass
class Region:
    """A submesh: ``vertices`` (m, 3), ``faces`` (t, 3) in local indices, ``to_global`` (m,) the
    input vertex index of every local vertex, ``face_global`` (t,) the input triangle index."""

    vertices: np.ndarray
    faces: np.ndarray
    to_global: np.ndarray
    face_global: np.ndarray
    _local: dict = field(default_factory=dict, repr=False)

    def local(self, global_index) -> np.ndarray:
        """Local indices of input vertex indices (-1 where not in the region)."""
        lut = self._local.get("lut")
        if lut is None:
            lut = {int(g): i for i, g in enumerate(self.to_global)}
            self._local["lut"] = lut
        return np.array([lut.get(int(g), -1) for g in np.atleast_1d(global_index)], dtype=np.int64)


def index_mask(n: int, index: np.ndarray) -> np.ndarray:
    """(n,) bool, True at ``index``."""
    m = np.zeros(n, dtype=bool)
    m[index] = True
    return m


def extract_region(vertices: np.ndarray, faces: np.ndarray, face_mask: np.ndarray) -> Region:
    """The submesh of the masked faces with its vertices renumbered (used vertices only)."""
    fid = np.flatnonzero(face_mask)
    f = faces[fid]
    used, inv = np.unique(f.ravel(), return_inverse=True)
    return Region(vertices[used], inv.reshape(-1, 3).astype(np.int64), used, fid)


def faces_near(
    vertices: np.ndarray,
    faces: np.ndarray,
    centers: np.ndarray,
    radii: np.ndarray,
    hull: bool | str = False,
    pad: float = 0.0,
) -> np.ndarray:
    """(T,) mask of the triangles that the geodesics we need can touch (Euclidean bounds only).

    ``hull=False``: geodesics of length <= radii[j] from centers[j]. Such a geodesic stays in the
    Euclidean ball B(c_j, r_j).
    ``hull=True``: geodesics from each centre c_i to the points p within r_j of every centre c_j
    (the polygon's points, when r_j bounds the distance from corner j to any of them). A point x on
    such a geodesic has |x - c_i| + |x - p| <= r_i, and p lies in the intersection H of the balls
    B(c_j, r_j), so |x - c_i| - r_i + max_j(|x - c_j| - r_j)^+ <= 0: a lens around the polygon,
    much smaller than the union of the balls.
    ``hull="core"``: only the intersection H itself (a region that the geodesics may leave: the
    caller checks, see :meth:`core.SurfacePolygon`).
    A triangle is kept when a vertex passes within its longest edge (+ ``pad``). Vertices outside
    the bounding box of the balls are skipped without computing distances.
    """
    centers = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
    radii = np.asarray(radii, dtype=np.float64).ravel()
    lo = (centers - radii[:, None]).min(0)
    hi = (centers + radii[:, None]).max(0)
    with np.errstate(invalid="ignore", over="ignore"):
        finite = np.isfinite(vertices).all(1)
        # a NaN/Inf vertex must not hide its faces (validation reports it): keep it as a candidate
        box = ~finite | ((vertices >= lo - pad).all(1) & (vertices <= hi + pad).all(1))
        cand_f = np.flatnonzero(box[faces].any(1))
        if len(cand_f) == 0:
            return np.zeros(len(faces), dtype=bool)
        fc = faces[cand_f]
        tri = vertices[fc]
        el = ((tri - np.roll(tri, 1, axis=1)) ** 2).sum(-1)
        longest = np.sqrt(np.max(np.where(np.isfinite(el), el, 0.0), axis=1))
        vid = np.flatnonzero(box)
        X = vertices[vid]
        sd = np.sqrt(((X[:, None, :] - centers[None]) ** 2).sum(-1)) - radii[None]  # (k, n)
        sd = np.where(np.isfinite(sd), sd, np.inf)
        if hull == "core":
            slack_v = sd.max(1)
        elif hull:
            slack_v = np.maximum(sd.max(1), 0.0) + sd.min(1)
        else:
            slack_v = sd.min(1)
        slack = np.full(len(vertices), np.inf)
        slack[vid] = slack_v
        # a NaN vertex of a face near the others takes its neighbours' slack (see above)
        fs = slack[fc]
        keep = fs.min(1) <= longest + pad
    mask = np.zeros(len(faces), dtype=bool)
    mask[cand_f[keep]] = True
    return mask


def _bowtie_vertices(faces: np.ndarray, n_vertices: int) -> np.ndarray:
    """Vertices where more than one boundary half-edge starts (their faces form 2+ fans)."""
    he = face_edges(faces)
    m = n_vertices
    und = np.sort(he, axis=1)
    _, inv, cnt = np.unique(und[:, 0] * m + und[:, 1], return_inverse=True, return_counts=True)
    starts = np.bincount(he[cnt[inv] == 1, 0], minlength=m)
    return np.flatnonzero(starts > 1)


def trim_region(region: Region, vertices: np.ndarray, faces: np.ndarray, protect: np.ndarray) -> Region:
    """Remove the bow-ties that cutting a region out of the mesh creates at its rim.

    A rim vertex can keep two separate fans of faces; where the input mesh itself is manifold at
    that vertex, the faces around it are dropped (repeatedly: a few rows at the rim, far from
    where distances are used). Genuine bow-ties of the input are left for validation to report.
    ``protect`` (k,) region-local vertices never trimmed (the corners).
    """
    for _ in range(50):
        bt = _bowtie_vertices(region.faces, len(region.vertices))
        if len(bt) == 0:
            return region
        g = region.to_global[bt]
        touch = np.isin(faces, g).any(1)
        sub = faces[touch]
        used, inv = np.unique(sub.ravel(), return_inverse=True)
        genuine = used[_bowtie_vertices(inv.reshape(-1, 3), len(used))]
        art = bt[~np.isin(g, genuine) & ~np.isin(bt, protect)]
        if len(art) == 0:
            return region
        drop = np.isin(region.faces, art).any(1)
        keep_ids = region.face_global[~drop]
        region = extract_region(vertices, faces, index_mask(len(faces), keep_ids))
    return region


def validate_region(region: Region, input_vertices: np.ndarray, n_input: int | None = None) -> None:
    """Refuse, with a message naming the input vertices, what pygeodesic cannot take.

    Checks (within the region only): finite coordinates, no zero-length edge or near-zero angle,
    no duplicate face, no edge shared by more than two faces, consistent orientation, no vertex
    whose faces form more than one fan (bow-tie). Raises :class:`MeshError`. ``n_input``: when
    ``input_vertices`` is a copy of the mesh with points inserted after its first ``n_input``
    vertices, those points are not named as vertices.
    """
    V, F, g = region.vertices, region.faces, region.to_global
    bad = ~np.isfinite(V).all(1)
    if bad.any():
        raise MeshError(
            "vertices with NaN or infinite coordinates near the polygon: "
            f"{format_vertices(g[bad], n_input=n_input)}; "
            "fix or delete them"
        )
    _refuse_duplicate_faces(F, len(V), g, n_input)
    he, ucnt, inv = _refuse_bad_edges(F, len(V), g, n_input)
    _refuse_far_off(V, F, g, input_vertices, n_input)
    _refuse_degenerate_faces(V, F, g, input_vertices, n_input)
    _refuse_bowties(he, ucnt, inv, len(V), g, input_vertices, n_input)


def _refuse_duplicate_faces(F: np.ndarray, m: int, g: np.ndarray, n_input) -> None:
    """Faces on the same three of the ``m`` region vertices (any order); ``g`` region -> input vertex."""
    # duplicate faces (same vertex set, any order)
    srt = np.sort(F, axis=1)
    if m < 2_000_000:  # m**3 < 2**63: one int64 key per face
        key = (srt[:, 0] * m + srt[:, 1]) * m + srt[:, 2]
        _, first, cnt = np.unique(key, return_index=True, return_counts=True)
    else:
        _, first, cnt = np.unique(srt, axis=0, return_index=True, return_counts=True)
    if (cnt > 1).any():
        dup = F[first[cnt > 1]]
        raise MeshError(
            f"duplicate faces near the polygon, on vertices {format_vertices(g[dup[0]], n_input=n_input)}"
            f" ({int((cnt > 1).sum())} duplicated); delete the duplicates "
            "(Merge by Distance, or select and delete the doubled faces)"
        )


def _refuse_bad_edges(F: np.ndarray, m: int, g: np.ndarray, n_input):
    """Edges shared by 3+ faces, or twice in the same direction (inconsistent orientation).
    Returns the half-edges (3t, 2), each undirected edge's face count and the half-edge -> edge map."""
    # edges: undirected multiplicity and directed orientation
    he = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    und = np.sort(he, axis=1)
    ukey = und[:, 0] * m + und[:, 1]
    uniq, inv, ucnt = np.unique(ukey, return_inverse=True, return_counts=True)
    if (ucnt > 2).any():
        k = uniq[ucnt > 2]
        verts = np.stack([k // m, k % m], 1)
        raise MeshError(
            f"non-manifold edges near the polygon (an edge shared by 3+ faces), between vertices "
            f"{format_vertices(g[verts[0]], n_input=n_input)}; {len(k)} such edges. Select > Select All by "
            "Trait > Non "
            "Manifold, then dissolve or separate the extra faces"
        )
    dkey = he[:, 0] * m + he[:, 1]
    _, dcnt = np.unique(dkey, return_counts=True)
    if (dcnt > 1).any():
        dk = np.unique(dkey)[dcnt > 1]
        raise MeshError(
            f"inconsistent face orientation near the polygon, at the edge between vertices "
            f"{format_vertices(g[[dk[0] // m, dk[0] % m]], n_input=n_input)}; recalculate normals (Mesh > "
            "Normals > "
            "Recalculate Outside)"
        )
    return he, ucnt, inv


def _refuse_far_off(V, F, g, input_vertices, n_input) -> None:
    # a vertex far off the rest of the surface (a stray 1e30) makes every face near it a needle
    # and the region's size meaningless: name it instead of its faces
    el = np.sqrt(((V[F] - V[np.roll(F, -1, axis=1)]) ** 2).sum(-1)).ravel()  # (3t,) edge p -> next
    typical = float(np.median(el)) if len(el) else 0.0
    if typical > 0:
        shortest = np.full(len(V), np.inf)
        np.minimum.at(shortest, F.ravel(), el)
        np.minimum.at(shortest, np.roll(F, -1, axis=1).ravel(), el)
        far = np.flatnonzero(shortest > FAR_OFF * typical)
        if len(far):
            raise MeshError(
                "vertices far off the surface near the polygon: "
                f"{format_vertices(g[far], input_vertices, n_input=n_input)}, each "
                f"at least {shortest[far].min():.3g} from its neighbours (edges there are ~{typical:.3g}); "
                "move them back or delete them"
            )


def _refuse_degenerate_faces(V, F, g, input_vertices, n_input) -> None:
    # degenerate triangles
    scale = float(np.ptp(V, axis=0).max()) or 1.0
    e0 = V[F[:, 1]] - V[F[:, 0]]
    e1 = V[F[:, 2]] - V[F[:, 1]]
    e2 = V[F[:, 0]] - V[F[:, 2]]
    ln = np.sqrt(np.stack([(e0**2).sum(1), (e1**2).sum(1), (e2**2).sum(1)], 1))
    short = ln.min(1) <= MIN_EDGE_REL * scale
    area2 = np.sqrt((np.cross(e0, -e2) ** 2).sum(1))
    # smallest angle ~ 2*area / (product of the two longest edges)
    ls = np.sort(ln, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        sin_min = area2 / (ls[:, 1] * ls[:, 2])
    thin = short | ~(sin_min > np.sin(MIN_ANGLE))
    if thin.any():
        t = np.flatnonzero(thin)
        raise MeshError(
            f"{len(t)} degenerate (zero-area or needle) faces near the polygon, on vertices "
            f"{format_vertices(g[F[t[0]]], input_vertices, n_input=n_input)}; use Mesh > Clean Up > "
            "Degenerate Dissolve "
            "or Merge by Distance"
        )


def _refuse_bowties(he, ucnt, inv, m: int, g, input_vertices, n_input) -> None:
    # bow-tie vertices: number of boundary half-edges leaving a vertex > 1, or a closed fan plus more
    boundary_he = ucnt[inv] == 1
    starts = np.bincount(he[boundary_he, 0], minlength=m)
    if (starts > 1).any():
        v = np.flatnonzero(starts > 1)
        raise MeshError(
            f"non-manifold vertices near the polygon (faces meeting only at a vertex): "
            f"{format_vertices(g[v], input_vertices, n_input=n_input)}; Select > Select All by Trait > Non "
            "Manifold and "
            "rip or separate them"
        )
    # interior vertex with two closed fans: detected by counting fan cycles in CornerTable


class CornerTable:
    """Per-corner geometry of a (validated, consistently oriented) triangle mesh.

    Attributes (C = 3 T corners): ``p, a, b`` (C,) vertex indices; ``la, lb`` (C,) lengths of the
    edges p->a and p->b; ``angle`` (C,) the triangle's angle at p; ``e1, e2`` (C, 3) an orthonormal
    frame of the triangle's plane with e1 along p->a and e2 towards b; ``succ`` (C,) the next corner
    around p counter-clockwise (the corner at p whose ``a`` is this corner's ``b``), -1 at a boundary.
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray):
        V, F = vertices, faces
        self.n_vertices = m = len(V)
        self.p = F.ravel()
        self.a = np.roll(F, -1, axis=1).ravel()
        self.b = np.roll(F, -2, axis=1).ravel()
        self.la, self.lb, self.e1, self.e2, self.angle = _corner_geometry(V, self.p, self.a, self.b)
        self.succ = _successors(self.p, self.a, self.b, m)
        self._index_vertices()

    @classmethod
    def after_split(cls, ct: CornerTable, vertices: np.ndarray, faces: np.ndarray) -> CornerTable:
        """The table of ``faces`` (T', 3) on ``vertices`` (M', 3), made from ``ct`` (the table of the
        same mesh before :func:`~core.corners.surface_point.insert_points` split some of its faces:
        they keep their rows, the pieces and new vertices are appended). Only the corners at the
        split faces' vertices are computed again; the arrays equal those of a new table."""
        T0 = len(ct.p) // 3
        F0 = ct.p.reshape(-1, 3)
        if len(faces) < T0 or len(vertices) < ct.n_vertices:
            raise ValueError(
                "after_split wants the split mesh of the table's mesh (rows kept, pieces appended)"
            )
        changed = np.flatnonzero((faces[:T0] != F0).any(1))
        touched = np.r_[changed, np.arange(T0, len(faces))]
        new = cls.__new__(cls)
        new.n_vertices = m = len(vertices)
        new.p = faces.ravel()
        new.a = np.roll(faces, -1, axis=1).ravel()
        new.b = np.roll(faces, -2, axis=1).ravel()
        C = len(new.p)
        corners = (3 * touched[:, None] + np.arange(3)).ravel()
        geo = _corner_geometry(vertices, new.p[corners], new.a[corners], new.b[corners])
        old = (ct.la, ct.lb, ct.e1, ct.e2, ct.angle)
        names = ("la", "lb", "e1", "e2", "angle")
        for name, o, g in zip(names, old, geo):
            arr = np.empty((C,) + o.shape[1:], dtype=o.dtype)
            arr[: len(o)] = o
            arr[corners] = g
            setattr(new, name, arr)
        # a corner's successor is a corner at its vertex: only those at the pieces' vertices (which
        # hold the split faces' vertices) change
        at = np.zeros(m, dtype=bool)
        at[faces[touched].ravel()] = True
        sel = np.flatnonzero(at[new.p])
        succ = np.empty(C, dtype=ct.succ.dtype)
        succ[: len(ct.succ)] = ct.succ
        local = _successors(new.p[sel], new.a[sel], new.b[sel], m)
        succ[sel] = np.where(local >= 0, sel[np.maximum(local, 0)], -1)
        new.succ = succ
        new._index_vertices()
        return new

    def _index_vertices(self) -> None:
        """vertex -> corners (CSR), valences and boundary vertices, from ``p`` and ``succ``."""
        m = self.n_vertices
        self.by_vertex = np.argsort(self.p, kind="stable")
        counts = np.bincount(self.p, minlength=m)
        self.vertex_start = np.concatenate([[0], np.cumsum(counts)])
        self.valence = counts
        self.boundary_vertex = np.zeros(m, dtype=bool)
        self.boundary_vertex[self.p[self.succ < 0]] = True

    def multi_fan_vertices(self) -> np.ndarray:
        """(k,) local vertices whose faces form more than one fan (e.g. two cones touching at their
        apexes), which pygeodesic silently does not propagate through."""
        start, _ = self._walk_fans()
        return np.unique(self.p[np.isnan(start)])

    def normals(self) -> np.ndarray:
        """(M, 3) unit vertex normals with Max's (1999) weights: sum over incident triangles of
        (e_a x e_b) / (|e_a|^2 |e_b|^2)."""
        # (e_a x e_b) / (|e_a|^2 |e_b|^2) = sin(angle) / (|e_a| |e_b|) * unit face normal
        w = (np.sin(self.angle) / (self.la * self.lb))[:, None] * np.cross(self.e1, self.e2)
        n = np.zeros((self.n_vertices, 3))
        np.add.at(n, self.p, w)
        ln = np.sqrt((n**2).sum(1))
        ln[ln == 0] = 1.0
        return n / ln[:, None]

    def normal_at(self, v: int) -> np.ndarray:
        """(3,) :meth:`normals` at vertex ``v`` alone (the same sum, in the same order)."""
        c = self.by_vertex[self.vertex_start[v] : self.vertex_start[v + 1]]
        w = (np.sin(self.angle[c]) / (self.la[c] * self.lb[c]))[:, None] * np.cross(self.e1[c], self.e2[c])
        n = np.zeros((1, 3))
        np.add.at(n, np.zeros(len(c), dtype=np.int64), w)
        ln = np.sqrt((n**2).sum(1))
        ln[ln == 0] = 1.0
        return (n / ln[:, None])[0]

    def twins(self) -> np.ndarray:
        """(C,) the twin of every half-edge p -> a (corner c = 3 t + k: from ``F[t, k]`` to
        ``F[t, k+1]``): the half-edge a -> p of the neighbouring triangle, -1 on the boundary. It is
        the edge b -> p of the corner whose successor is c."""
        C = len(self.p)
        pred = np.full(C, -1, dtype=np.int64)
        has = self.succ >= 0
        pred[self.succ[has]] = np.flatnonzero(has)
        return np.where(pred >= 0, pred - pred % 3 + (pred + 2) % 3, -1)

    def _walk_fans(self) -> tuple[np.ndarray, np.ndarray]:
        """Walk every vertex's fan from its first corner: (start (C,) angle of each corner's edge
        p->a from the fan's first edge, NaN for corners of a second fan; total (M,) angle sum)."""
        cached = getattr(self, "_fans", None)
        if cached is not None:
            return cached
        m = self.n_vertices
        C = len(self.p)
        has_pred = np.zeros(C, dtype=bool)
        has_pred[self.succ[self.succ >= 0]] = True
        # first corner of each vertex: one without predecessor if any (boundary), else the lowest
        cand = np.where(has_pred, C + np.arange(C), np.arange(C))
        first = np.full(m, 2 * C, dtype=np.int64)
        np.minimum.at(first, self.p, cand)
        first = np.where(first >= C, first - C, first)
        used = first < C
        start = np.full(C, np.nan)
        total = np.zeros(m)
        cur = first[used].copy()
        acc = np.zeros(len(cur))
        vid = np.flatnonzero(used)
        for _ in range(int(self.valence.max()) + 1):
            ok = cur >= 0
            ok[ok] &= np.isnan(start[cur[ok]])
            if not ok.any():
                break
            start[cur[ok]] = acc[ok]
            acc[ok] += self.angle[cur[ok]]
            total[vid[ok]] = acc[ok]
            nxt = np.full(len(cur), -1)
            nxt[ok] = self.succ[cur[ok]]
            cur = nxt
        self._fans = (start, total)
        return start, total

    def ring_angles(self) -> tuple[np.ndarray, np.ndarray]:
        """Welch–Witkin flattening of every one-ring.

        Returns ``start`` (C,): the angle, around p and counter-clockwise from p's first corner, at
        which corner c's edge p->a lies, and ``scale`` (M,): 2 pi / (angle sum) at interior vertices
        (1 at boundary vertices), so that ``scale[p] * (start + phi)`` is the flattened polar angle
        of a direction at angle phi inside corner c. Walks all fans at once (max valence steps).
        """
        start, total = self._walk_fans()
        if np.isnan(start).any():
            bad = np.unique(self.p[np.isnan(start)])
            raise MeshError(
                f"non-manifold vertices (region-local {bad[:5].tolist()}): their faces form more "
                "than one fan; rip or separate them"
            )
        scale = np.where(self.boundary_vertex | (total <= 0), 1.0, 2 * np.pi / np.where(total > 0, total, 1))
        return start, scale


def _corner_geometry(V: np.ndarray, p: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple:
    """(la, lb, e1, e2, angle) of the corners (p, a, b) (each (C,)), as :class:`CornerTable` keeps them."""
    va = V[a] - V[p]
    vb = V[b] - V[p]
    la = np.sqrt((va**2).sum(1))
    lb = np.sqrt((vb**2).sum(1))
    e1 = va / la[:, None]
    proj = (vb * e1).sum(1)
    perp = vb - proj[:, None] * e1
    e2 = perp / np.sqrt((perp**2).sum(1))[:, None]
    return la, lb, e1, e2, np.arctan2((vb * e2).sum(1), proj)


def _successors(p: np.ndarray, a: np.ndarray, b: np.ndarray, m: int) -> np.ndarray:
    """(C,) for corners (p, a, b): the index (among them) of the corner whose (p, a) is this one's
    (p, b), the next corner around p counter-clockwise; -1 where none (a boundary)."""
    if len(p) == 0:
        return np.zeros(0, dtype=np.int64)
    key_pa = p * m + a
    order = np.argsort(key_pa)
    sk = key_pa[order]
    want = p * m + b
    pos = np.clip(np.searchsorted(sk, want), 0, len(sk) - 1)
    return np.where(sk[pos] == want, order[pos], -1)
