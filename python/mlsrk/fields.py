"""The per-particle fields, declared once in the core: name, units and meaning.

The fields are the core's table (CORE_FIELDS): Simulation's views and frames, checkpoints
and scene files' [output] fields iterate it; FIELD_TABLE labels colour bars (``render``)
and describes the fields of ``read_results`` (``Results.fields``). A field a writer adds
that is not here still reads, with units "" and no description."""

from __future__ import annotations

from dataclasses import dataclass

from . import _core

__all__ = ["FieldInfo", "FIELD_TABLE", "FRAME_FIELDS", "STATE_FIELDS", "CORE_FIELDS",
           "field_info"]


@dataclass(frozen=True)
class FieldInfo:
    """One per-particle field: its name, SI units ("1" for a ratio, "" when unknown), a
    one-line description, and, once read from a file, its per-particle shape and dtype."""
    name: str
    units: str
    description: str
    shape: tuple = ()
    dtype: str = "float64"

    @property
    def label(self) -> str:
        """'name (units)' for axes and colour bars."""
        return f"{self.name} ({self.units})" if self.units not in ("", "1") else self.name


#: The core's per-particle field table (cpp/include/mlsrk/core/particles.hpp, for_each_field,
#: and particle_fields.hpp): one dict per field with name (the core's view and checkpoint
#: dataset), frame_name (in results files, "" if not written), shape ("scalar", "vector",
#: "matrix", "phases"), dtype, unit, doc, checkpoint, when ("always", "plastic",
#: "mixture": which scenes' frames hold it) and positive.
CORE_FIELDS: tuple = tuple(_core.particle_fields())

#: Fields of results files by their frame name (units of "volume", m^d, depend on the
#: dimension: m³ in 3D, m² in 2D); "positions" are the points, "speed" is derived by
#: the renderers.
FIELD_TABLE = {
    "positions": FieldInfo("positions", "m", "particle centre"),
    **{f["frame_name"]: FieldInfo(f["frame_name"], f["unit"], f["doc"], dtype=str(f["dtype"]))
       for f in CORE_FIELDS if f["frame_name"]},
    "speed": FieldInfo("speed", "m/s", "|u|, derived from velocity"),
}

#: Names of the fields a results file can hold.
FRAME_FIELDS = tuple(f["frame_name"] for f in CORE_FIELDS if f["frame_name"])
#: The core's views saved and restored by checkpoints.
STATE_FIELDS = tuple(f["name"] for f in CORE_FIELDS if f["checkpoint"])


def field_info(name: str, dim: int = 3, shape=(), dtype: str = "float64") -> FieldInfo:
    """The FieldInfo of `name` (units for `dim`), with the given shape and dtype."""
    base = FIELD_TABLE.get(name, FieldInfo(name, "", ""))
    units = base.units.replace("^d", "³" if dim == 3 else "²")
    return FieldInfo(base.name, units, base.description, tuple(shape), str(dtype))
