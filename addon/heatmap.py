# SPDX-License-Identifier: GPL-3.0-or-later
"""Heat-map colouring of one coordinate with iso-lines, as in the paper's figures (pure NumPy)."""
import numpy as np

OUTSIDE = (0.55, 0.55, 0.55, 1.0)
LINE = (0.02, 0.02, 0.02, 1.0)


def jet(t):
    """Blue (0) -> cyan -> green -> yellow -> red (1), in display (sRGB) space."""
    t = np.clip(np.asarray(t, np.float64), 0.0, 1.0)
    r = np.clip(1.5 - np.abs(4.0 * t - 3.0), 0.0, 1.0)
    g = np.clip(1.5 - np.abs(4.0 * t - 2.0), 0.0, 1.0)
    b = np.clip(1.5 - np.abs(4.0 * t - 1.0), 0.0, 1.0)
    return np.stack([r, g, b], -1)


def srgb_to_linear(c):
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def value_range(values):
    """Colour range: always spans [0, 1] and widens to include negatives (and values above 1)."""
    if len(values) == 0:
        return 0.0, 1.0
    return min(0.0, float(np.min(values))), max(1.0, float(np.max(values)))


def iso_line_vertices(values, inside, edges, levels):
    """Vertices nearest to where an iso-line (value = k / levels, any integer k) crosses an edge."""
    mark = np.zeros(len(values), bool)
    if levels <= 0 or len(edges) == 0:
        return mark
    e = edges[inside[edges[:, 0]] & inside[edges[:, 1]]]
    a, b = values[e[:, 0]] * levels, values[e[:, 1]] * levels
    la, lb = np.floor(a), np.floor(b)
    cross = la != lb
    e, a, b, la, lb = e[cross], a[cross], b[cross], la[cross], lb[cross]
    level = np.maximum(la, lb)                     # the first level above the lower end point
    da, db = np.abs(a - level), np.abs(b - level)
    pick = np.where(da <= db, e[:, 0], e[:, 1])
    # on coarse meshes (an edge spans a whole level or more) only vertices close to the level count,
    # so lines stay lines instead of flooding the map
    near = np.minimum(da, db) <= 0.25
    mark[pick[near]] = True
    # a vertex exactly on a level (e.g. every corner for levels 0 and 1) is on its line too
    on = inside & np.isclose(values * levels, np.round(values * levels), atol=1e-9)
    return mark | on


def heat_colors(values, inside, edges, levels=20):
    """(M, 4) linear RGBA colours: jet inside the polygon, grey outside, dark iso-lines."""
    values = np.asarray(values, np.float64)
    inside = np.asarray(inside, bool)
    out = np.empty((len(values), 4))
    out[:] = OUTSIDE
    lo, hi = value_range(values[inside])
    t = (values[inside] - lo) / (hi - lo)
    out[inside, :3] = jet(t)
    out[:, :3] = srgb_to_linear(out[:, :3])
    lines = iso_line_vertices(values, inside, np.asarray(edges, np.int64).reshape(-1, 2), levels)
    out[lines] = LINE
    return out
