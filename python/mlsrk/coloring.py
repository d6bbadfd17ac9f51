"""What the pictures colour by, shared by the 2D (matplotlib) and 3D (VTK) renderers: the
colour choices, the scene's own choice, material colours and per-frame colour ranges.

Colour ranges are percentiles of the frame drawn (``color_range="frame"``, the default),
so a movie whose pressure peaks once at impact does not leave every other frame dark; the
colour bar shows each frame's range. ``color_range="run"`` fixes one range over the
frames drawn instead."""

from __future__ import annotations

import numpy as np

__all__ = ["COLORS", "COLOR_RANGES", "scene_color", "check_color", "MaterialStyle",
           "material_styles", "scalar_values", "value_range", "colorbar_label", "CMAPS"]

COLORS = ("material", "speed", "pressure", "concentration")
COLOR_RANGES = ("frame", "run")
CMAPS = {"speed": "viridis", "pressure": "magma", "concentration": "RdYlBu_r"}
# Percentiles of a frame's values that span the colour map.
_PERCENTILES = {"speed": (0.0, 99.5), "pressure": (1.0, 99.0)}
_FLUID_COLORS = ["#2b7bd6", "#58b8e8", "#1f4e9a"]
_SOLID_COLORS = ["#e8833a", "#5aa64a", "#c2455e", "#8c6bb1", "#d4b43a", "#6b8e9e"]


def scene_color(res) -> str:
    """The colouring the run's scene file chose (``[output] color``), else "material"."""
    scene = (res.attributes or {}).get("scene") or {}
    color = (scene.get("output") or {}).get("color")
    if color is None and scene.get("toml"):
        # results written before the scene's output table was stored: read its TOML
        try:
            import tomllib
        except ModuleNotFoundError:  # Python 3.10
            import tomli as tomllib
        try:
            color = tomllib.loads(scene["toml"]).get("output", {}).get("color")
        except (tomllib.TOMLDecodeError, AttributeError, TypeError):
            color = None
    return color if color in COLORS else "material"


def check_color(res, color) -> str:
    """`color` (None: the scene's choice) checked against COLORS and the fields of res."""
    if color is None:
        color = scene_color(res)
    if color not in COLORS:
        raise ValueError(f"color must be one of {', '.join(COLORS)}, got {color!r}")
    if color == "concentration" and "concentration" not in res.field_names:
        raise ValueError(f"{res.path} has no 'concentration' field (fields: "
                         f"{', '.join(res.field_names)}); pick --color material, speed or "
                         f"pressure")
    need = {"speed": "velocity", "pressure": "pressure", "material": "material"}.get(color)
    if need and need not in res.field_names:
        raise ValueError(f"{res.path} has no {need!r} field, needed for color {color!r}")
    return color


class MaterialStyle:
    """How one material is drawn: label, RGB colour (0..1) and whether it is a fluid
    (fluids are drawn see-through in 3D when solids share the scene)."""

    def __init__(self, label: str, rgb, fluid: bool):
        self.label, self.rgb, self.fluid = label, tuple(rgb), bool(fluid)


def _is_fluid(m: dict) -> bool:
    if m.get("type") == "Mixture":
        return all(_is_fluid(p) for p in m.get("phases") or [{}])
    from .materials import MODELS  # the core's model table: which laws are fluids
    model = MODELS.get(m.get("type"))
    return bool(model and model["fluid"])


def material_styles(attributes: dict) -> list:
    """One MaterialStyle per material of the run: fluids in blues, solids in warm colours,
    in material order; labelled with the scene's material names."""
    from matplotlib.colors import to_rgb

    mats = attributes.get("materials") or []
    names = (attributes.get("scene") or {}).get("material_names") or []
    styles, nf, ns = [], 0, 0
    for i, m in enumerate(mats if mats else [{"type": "?"}] * 8):
        fluid = _is_fluid(m)
        hexc = _FLUID_COLORS[nf % len(_FLUID_COLORS)] if fluid else _SOLID_COLORS[ns % len(_SOLID_COLORS)]
        nf, ns = nf + fluid, ns + (not fluid)
        label = names[i] if i < len(names) else f"material {i}"
        styles.append(MaterialStyle(f"{label} ({m.get('type', '?')})", to_rgb(hexc), fluid))
    return styles


def scalar_values(frame: dict, color: str) -> np.ndarray:
    """The per-particle scalar that `color` maps (speed, pressure, first phase fraction)."""
    if color == "speed":
        return np.linalg.norm(frame["velocity"], axis=1)
    if color == "pressure":
        return np.asarray(frame["pressure"], float)
    c = np.asarray(frame["concentration"], float)
    return c if c.ndim == 1 else c[:, 0]


def value_range(values, color: str) -> tuple:
    """(lo, hi) of the colour map for these values: percentiles for speed and pressure
    (robust to a few outliers), [0, 1] for concentrations; never empty."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if color == "concentration" or v.size == 0:
        lo, hi = (min(0.0, float(v.min())), max(1.0, float(v.max()))) if v.size else (0.0, 1.0)
    else:
        lo, hi = (float(x) for x in np.percentile(v, _PERCENTILES[color]))
        if color == "speed":
            lo = 0.0
    if not hi > lo:
        hi = lo + (abs(lo) * 1e-3 or 1.0)
    return lo, hi


def colorbar_label(color: str, res=None) -> str:
    """'speed (m/s)', 'pressure (Pa)', 'concentration of PHASE' for colour bars."""
    if color == "concentration":
        names = _mixture_phase_names(res)
        return f"fraction of {names[0]}" if names else "concentration (phase 0)"
    from .fields import FIELD_TABLE
    return FIELD_TABLE[color].label


def _mixture_phase_names(res) -> list:
    """Phase names of the scene's first Mixture, from the scene TOML (if stored)."""
    if res is None:
        return []
    scene = (res.attributes or {}).get("scene") or {}
    text = scene.get("toml")
    if not text:
        return []
    try:
        try:
            import tomllib
        except ModuleNotFoundError:  # Python 3.10
            import tomli as tomllib
        mats = tomllib.loads(text).get("materials", {})
    except Exception:  # a scene that does not parse only loses the label
        return []
    for m in mats.values():
        if isinstance(m, dict) and m.get("type") == "Mixture":
            return [str(p) for p in m.get("phases", [])]
    return []
