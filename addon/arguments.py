# SPDX-License-Identifier: GPL-3.0-or-later
"""Checks of operator properties before an operator does anything.

Blender clamps a value beyond a property's hard ``min``/``max`` without a word (a script's width of
-1 would become the minimum, a corner index of -1 vertex 0), and lets NaN and infinities through.
So the properties checked here have soft limits only, and every operator declares in ``checked``
what each property must be; :func:`check` refuses anything else with a message naming the property
and its valid range (the same checks as the core's arguments, :mod:`core.inputs`), before anything
is read or written.

``checked`` entries: ``(property, kind, *limits)`` with kind

* ``"length"``: a finite number > 0; ``"distance"``: a finite number >= 0;
* ``"angle"``: a finite number (radians);
* ``"vector"``: finite numbers (any length);
* ``"whole"``: a whole number in limits[0]..limits[1] (limits[1] None: no maximum).
"""

import numpy as np

from ..core import inputs
from .errors import UserError

#: what Blender stores for an infinity given to a float property (it clamps to the float32 range)
FLT_MAX = float(np.finfo(np.float32).max)


def _unclamped(value):
    """A float property's value with Blender's stand-in for an infinity (+-FLT_MAX) read as one."""
    if isinstance(value, float) and abs(value) >= FLT_MAX:
        return float(np.copysign(np.inf, value))
    return value


def length(value, name: str, allow_zero: bool = False) -> float:
    """A finite number > 0 (>= 0 with ``allow_zero``), else UserError naming ``name``."""
    return inputs.as_length(_unclamped(value), name, UserError, allow_zero=allow_zero)


def angle(value, name: str) -> float:
    """A finite number of radians (reduced into [-pi, pi] beyond one turn), else UserError."""
    return inputs.as_angle(_unclamped(value), name, UserError)


def vector(value, name: str) -> np.ndarray:
    """A sequence of finite numbers (a location, an offset), else UserError naming ``name``."""
    vals = tuple(_unclamped(float(v)) for v in value)
    return inputs.as_vector(vals, len(vals), name, UserError)


def whole(value, name: str, minimum: int, maximum: int | None = None) -> int:
    """A whole number in minimum..maximum, else UserError naming ``name``."""
    return inputs.as_count(value, name, minimum, UserError, maximum=maximum)


_KINDS = {
    "length": lambda v, n: length(v, n),
    "distance": lambda v, n: length(v, n, allow_zero=True),
    "angle": angle,
    "vector": vector,
    "whole": whole,
}


def check(op) -> None:
    """Refuse (UserError) the first property of operator ``op`` outside what its ``checked`` says."""
    for prop, kind, *limits in getattr(op, "checked", ()):
        _KINDS[kind](getattr(op, prop), prop, *limits)
