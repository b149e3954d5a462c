# SPDX-License-Identifier: GPL-3.0-or-later
"""Heat-map colouring of one coordinate with iso-lines, as in the paper's figures (pure NumPy)."""

import numpy as np

OUTSIDE = (0.55, 0.55, 0.55, 1.0)
LINE_SHADE = 0.12  # iso-lines: the heat colour, darkened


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
    """Vertices on an iso-line (value = k / levels for any integer k, negatives included).

    A vertex is on a line when it is the end nearer to a level of an edge that level crosses, and
    the level is within half of the value change along its edges (a quarter level at most on
    coarse meshes): lines are one vertex wide and unbroken on meshes finer than the levels.
    """
    values = np.asarray(values, np.float64)
    inside = np.asarray(inside, bool)
    mark = np.zeros(len(values), bool)
    if levels <= 0 or len(edges) == 0:
        return mark
    e = edges[inside[edges[:, 0]] & inside[edges[:, 1]]]
    s = values * levels
    su, sw = s[e[:, 0]], s[e[:, 1]]
    step = np.zeros(len(values))
    d = np.abs(su - sw)
    np.maximum.at(step, e[:, 0], d)
    np.maximum.at(step, e[:, 1], d)
    off = np.abs(s - np.round(s))
    tol = np.minimum(0.5 * step, 0.25)
    # the end of each crossing edge nearer to the level it crosses
    lo, hi = np.minimum(su, sw), np.maximum(su, sw)
    cross = np.ceil(lo) <= np.floor(hi)
    near_u = off[e[:, 0]] <= off[e[:, 1]]
    nearer = np.zeros(len(values), bool)
    nearer[e[cross & near_u, 0]] = True
    nearer[e[cross & ~near_u, 1]] = True
    return inside & (((off <= tol) & nearer) | (off < 1e-9))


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
    out[lines, :3] *= LINE_SHADE
    return out
