"""Materials (docs/design.md §8), in SI units. The classes Fluid, NeoHookean, Snow, Sand
and VonMises are generated from the core's model table (material_models.hpp): their
parameters, defaults, ranges and docs are the table's, the core checks them once, at
construction, and converts them to its parameters (to_core). Mixture combines them; which
may mix with which is the core's rule (may_join_mixture)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, asdict

import numpy as np

from . import _core, _validate


#: The core's material models (cpp/include/mlsrk/materials/material_models.hpp): name, paper,
#: kind, doc, plastic, fluid_phases and the parameters (name, default, range, unit, doc).
MODELS: dict = {m["name"]: m for m in _core.material_models()}


def _check_value(info: dict, value):
    """The type of one parameter's value (numbers as strings or booleans are refused; a bool
    for a number with a true_value stands for it); the ranges are the core's."""
    name = info["name"]
    if info["kind"] == "bool":
        return _validate.boolean(name, value)
    if info["optional"] and value is None:
        return None
    if isinstance(value, (bool, np.bool_)) and not math.isnan(info["true_value"]):
        return info["true_value"] if value else 0.0
    v = _validate.number(name, value)
    if info["unit"] == "deg":
        _degrees_warning(name, v)
    return v


def _post_init(self):
    for info in type(self)._row["params"]:
        given = getattr(self, info["name"])
        v = _check_value(info, given)
        if isinstance(given, (bool, np.bool_)) and info["kind"] != "bool":
            object.__setattr__(self, info["name"], v)  # True for a number: its true_value
    self.to_core()  # the core checks the ranges and the model's own conditions


def _to_core(self) -> "_core.MaterialParams":
    """The core's parameters (a fresh copy: callers may change it, e.g. a Mixture)."""
    return _core.material_params(type(self).model, [
        math.nan if getattr(self, i["name"]) is None else float(getattr(self, i["name"]))
        for i in type(self)._row["params"]])


def _describe(self) -> dict:
    return {"type": type(self).__name__, **asdict(self)}


def _material_class(model: dict) -> type:
    """A frozen dataclass for one row of the core's model table: its parameters as fields
    (in the table's order, with its defaults), checked at construction by the core."""
    fields = []
    for info in model["params"]:
        kind = "bool" if info["kind"] == "bool" else ("float | None" if info["optional"] else "float")
        fields.append((info["name"], kind) if info["required"] else
                      (info["name"], kind, dataclasses.field(default=info["default"])))
    lines = [model["doc"]]
    if model["paper"]:
        lines.append(f"Model: {model['paper']}.")
    for info in model["params"]:
        unit = f"{info['unit']}, " if info["unit"] and info["unit"] != "1" else ""
        rng = "True or False" if info["kind"] == "bool" else _range_text(info)
        default = "required" if info["required"] else f"default {info['default']!r}"
        lines.append(f"{info['name']}: {info['doc']} ({unit}{rng}; {default}).")
    cls = dataclasses.make_dataclass(
        model["name"], fields, frozen=True,
        namespace={"__post_init__": _post_init, "to_core": _to_core, "describe": _describe,
                   "model": model["name"], "_row": model, "paper": model["paper"], "plastic": model["plastic"],
                   "fluid": model["fluid"], "flows": model["flows"], "granular": model["granular"],
                   "kind": model["kind"],
                   "sound_speed": property(lambda self: self.to_core().sound_speed(),
                                           doc="speed of longitudinal waves at rest (m/s)")})
    if any(i["name"] == "youngs_modulus" for i in model["params"]):
        cls.mu = property(lambda self: self.to_core().mu, doc="Lamé μ (Pa)")
        cls.lam = property(lambda self: self.to_core().lambda_, doc="Lamé λ (Pa)")
    cls.__doc__ = "\n\n    ".join(lines)
    cls.__module__ = __name__
    cls.__init__ = _validate.checked_keywords(cls.__init__)
    return cls


def _range_text(info) -> str:
    lo, hi = info["lo"], info["hi"]
    if math.isinf(hi):
        return f"{'>' if info['lo_open'] else '>='} {lo:g}"
    return f"in {'(' if info['lo_open'] else '['}{lo:g}, {hi:g}{')' if info['hi_open'] else ']'}"


def _degrees_warning(name: str, value) -> None:
    """Angles are in degrees; a value below π/2 looks like radians (0.6 rad = 34.4°)."""
    v = float(value)
    if 0.0 < v < math.pi / 2:
        _validate.warn(f"{name}={value!r} is taken in degrees ({v:g}°, nearly frictionless); "
                       f"if you meant radians, pass {math.degrees(v):.4g}", stacklevel=6)


for _model in MODELS.values():
    globals()[_model["name"]] = _material_class(_model)
Fluid, NeoHookean, Snow, Sand, VonMises = (globals()[n] for n in
                                          ("Fluid", "NeoHookean", "Snow", "Sand", "VonMises"))
#: The model classes (Mixture aside), and those with a return mapping.
MODEL_CLASSES = tuple(globals()[n] for n in MODELS)
PLASTIC = tuple(c for c in MODEL_CLASSES if c.plastic)


_RULES = {"linear": "Linear", "geometric": "Geometric", "harmonic": "Harmonic"}
MAX_PHASES = 4


@dataclass(frozen=True)
class Mixture:
    """A material whose parameters depend on per-particle concentrations c (volume
    fractions of the phases, Σ c = 1; prescribed, see Simulation.set_concentrations).

    phases: 1 to 4 materials of one type (e.g. dry and wet Sand, or a strong and a weak
    VonMises), or Fluid phases next to one solid type (NeoHookean, Sand, VonMises): the
    mixture then behaves as that solid type, and a Fluid phase enters with no shear
    modulus, λ = its bulk modulus, no yield strength and its viscosity, so that a particle
    turns from solid to liquid as its fluid concentration rises (dissolution, wetting;
    use rule="linear" there: the geometric and harmonic rules send the yield parameters to
    0 as soon as any fluid is present). rule: how moduli, bulk modulus and viscosities mix: "linear" Σ c_k q_k
    (Voigt, default), "geometric" Π q_k^{c_k} (log-linear, usual for viscosity), "harmonic"
    1/Σ(c_k/q_k) (Reuss, the soft phase dominates). Rest density always mixes linearly,
    ρ_rest(c) = Σ c_k ρ_k, and a change of it changes the particle's rest volume:
    F = F_e F_p F_r with F_r = (ρ⁰_rest/ρ_rest(c))^{1/d} I (mass is kept).
    Yield parameters (θc, θs, friction angle, cohesion, yield stress, plastic viscosity)
    mix with the same rule, then blend from phase 0's (the dry/strong phase) by
    s = smoothstep((1 − c_0 − yield_threshold)/yield_width): a particle keeps phase 0's
    strength until the other phases pass the threshold. yield_threshold: in [0, 1), or
    None (default) for plain mixing; yield_width: in (0, 1]. yield_rule: the rule for the
    yield parameters alone (default: `rule`); e.g. rule="linear" with
    yield_rule="harmonic" keeps the stiffness of a wetted solid but lets a little fluid
    take most of its strength (harmonic mixing with a zero-strength phase gives 0)."""

    phases: tuple
    rule: str = "linear"
    yield_threshold: float | None = None
    yield_width: float = 0.1
    yield_rule: str | None = None

    def __post_init__(self):
        phases = tuple(self.phases)
        object.__setattr__(self, "phases", phases)
        if not 1 <= len(phases) <= MAX_PHASES:
            raise ValueError(f"phases must hold 1 to {MAX_PHASES} materials, got {len(phases)}")
        if not all(isinstance(m, MODEL_CLASSES) for m in phases):
            raise ValueError(f"phases must be mlsrk materials ({', '.join(MODELS)}), got "
                             f"{[type(m).__name__ for m in phases]}")
        kind = next((m for m in phases if not m.fluid), phases[0]).kind
        if not all(_core.may_join_mixture(kind, m.kind) for m in phases):  # the core's rule
            with_fluid = [n for n, m in MODELS.items() if m["fluid_phases"]]
            raise ValueError(f"phases must be materials of one type ({', '.join(MODELS)}), or "
                             f"Fluid phases with one of {', '.join(with_fluid)}; got "
                             f"{[type(m).__name__ for m in phases]}")
        if self.rule not in _RULES:
            raise ValueError(f"rule must be one of {sorted(_RULES)}, got {self.rule!r}")
        if self.yield_rule is not None and self.yield_rule not in _RULES:
            raise ValueError(f"yield_rule must be one of {sorted(_RULES)} or None, got {self.yield_rule!r}")
        if self.yield_threshold is not None:
            _validate.in_range("yield_threshold", self.yield_threshold, 0.0, 1.0, hi_open=True)
        _validate.in_range("yield_width", self.yield_width, 0.0, 1.0, lo_open=True)

    @property
    def num_phases(self) -> int:
        return len(self.phases)

    @property
    def plastic(self) -> bool:
        return self.kind_material.plastic

    @property
    def kind_material(self):
        """The phase whose kind the mixture has: the first solid phase, else phase 0."""
        return next((m for m in self.phases if not m.fluid), self.phases[0])


    def to_core(self, phase_indices) -> "_core.MaterialParams":
        p = self.kind_material.to_core()
        p.phases = len(self.phases)
        idx = list(phase_indices) + [0] * (MAX_PHASES - len(phase_indices))
        p.phase_material = idx
        p.rule = getattr(_core.MixRule, _RULES[self.rule])
        p.yield_threshold = -1.0 if self.yield_threshold is None else float(self.yield_threshold)
        p.yield_width = float(self.yield_width)
        p.yield_rule = getattr(_core.MixRule, _RULES[self.yield_rule or self.rule])
        return p

    def params(self, c) -> "_core.MaterialParams":
        """The mixed core parameters at concentrations c (for inspection and tests)."""
        c = concentration_vector(c, len(self.phases))
        mats = [m.to_core() for m in self.phases]
        return _core.mix_params(self.to_core(range(len(self.phases))), mats, list(c))

    def describe(self) -> dict:
        return {"type": "Mixture", "phases": [m.describe() for m in self.phases], "rule": self.rule,
                "yield_threshold": self.yield_threshold, "yield_width": self.yield_width,
                "yield_rule": self.yield_rule}


def concentration_vector(c, k: int, *, name: str = "concentration") -> np.ndarray:
    """One concentration vector of k phases checked (finite, ≥ 0, Σ = 1 within 1e-6),
    zero-padded to MAX_PHASES."""
    a = np.atleast_2d(np.asarray(c, dtype=float))
    return concentration_rows(a, k, name=name)[0]


def concentration_rows(a, k: int, *, name: str = "concentration") -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != k:
        raise ValueError(f"{name} must have {k} entries per particle (one per phase), got shape {a.shape}")
    bad = np.flatnonzero(~np.all(np.isfinite(a) & (a >= 0.0), axis=1))
    if bad.size:
        raise ValueError(f"{name} must be finite and >= 0; bad rows {bad[:10].tolist()}")
    s = a.sum(axis=1)
    bad = np.flatnonzero(np.abs(s - 1.0) > 1e-6)
    if bad.size:
        raise ValueError(f"{name} must sum to 1 per particle; rows {bad[:10].tolist()} sum to "
                         f"{s[bad[:3]].tolist()}")
    out = np.zeros((len(a), MAX_PHASES))
    out[:, :k] = a / s[:, None]
    return out


Material = Fluid | NeoHookean | Snow | Sand | VonMises | Mixture


Mixture.__init__ = _validate.checked_keywords(Mixture.__init__)  # misspelt keywords name the allowed ones
