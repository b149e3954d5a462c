# SPDX-License-Identifier: GPL-3.0-or-later
"""What the panel shows of the stored polygon: whether coordinates are stored for it and still belong
to it and to the mesh's current shape (:func:`status`, Object Mode data)."""

from .. import coords, meshdata, selection
from ..errors import UserError


class Status:
    """The stored polygon and whether the stored coordinates belong to it and to the current shape."""

    def __init__(self, corners=None, state="none", message="", computed=None):
        self.corners = corners  # stored corners (vertex index array, or surface points) or None
        self.state = state  # none | damaged | not_computed | current | stale_polygon |
        self.message = message  #   stale_geometry | stale_attributes | topology
        self.computed = computed  # the state dict when coordinates were computed


STATE_TEXT = {
    "none": "No polygon stored",
    "damaged": "Stored polygon is damaged",
    "not_computed": "Not computed",
    "current": "Up to date",
    "stale_polygon": "Out of date: computed for another polygon",
    "stale_geometry": "Out of date: the mesh changed",
    "stale_attributes": "Out of date: coordinate attributes were edited",
    "topology": "Cannot compute: a modifier changes the topology",
}


def polygon_status(corners, st) -> Status | None:
    """The status the stored ``corners`` and state ``st`` decide alone (no polygon, not computed, or
    computed for another polygon), in any mode; None when the mesh must be checked too."""
    if corners is None:
        return Status(None, "none", STATE_TEXT["none"])
    if st is None or ("corner_list" not in st and "corner_points" not in st):
        return Status(corners, "not_computed", STATE_TEXT["not_computed"])
    if not coords.state_matches(st, corners):
        return Status(corners, "stale_polygon", STATE_TEXT["stale_polygon"], dict(st))
    return None


def status(obj, geom=None) -> Status:
    """What is stored on ``obj``'s mesh and whether it is up to date (Object Mode data)."""
    me = obj.data
    try:
        corners = selection.stored_corners(me)
    except UserError as ex:
        return Status(None, "damaged", str(ex))
    st = coords.state(me)
    known = polygon_status(corners, st)
    if known is not None:
        return known
    computed = dict(st)
    if geom is None:
        try:
            geom = meshdata.Geometry(obj)
        except UserError as ex:
            return Status(corners, "topology", str(ex), computed)
    if st.get("fingerprint") != geom.fingerprint():
        return Status(corners, "stale_geometry", STATE_TEXT["stale_geometry"], computed)
    if st.get("checksum") != coords.attribute_checksum(me, len(corners)):
        return Status(corners, "stale_attributes", STATE_TEXT["stale_attributes"], computed)
    return Status(corners, "current", STATE_TEXT["current"], computed)
