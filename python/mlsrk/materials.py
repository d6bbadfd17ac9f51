"""Materials (docs/design.md §8), in SI units. Each validates its parameters once, at
construction, and knows how to describe itself to the C++ core."""

from __future__ import annotations

import math
from dataclasses import dataclass, asdict

import numpy as np

from . import _core, _validate


@dataclass(frozen=True)
class Fluid:
    """Weakly compressible Newtonian fluid.

    density: rest density ρ (kg/m³, > 0). bulk_modulus: K (Pa, > 0); the equation of
    state is p = K/γ (J^−γ − 1) and the sound speed is √(K/ρ): pick K so that the sound
    speed is about 10× the fastest flow speed. viscosity: dynamic shear viscosity μ_v
    (Pa·s, ≥ 0). bulk_viscosity: ζ_v (Pa·s, ≥ 0). gamma: EOS exponent (≥ 1).
    volume_correction: in [0, 1]; each step, J relaxes toward the volume estimated from
    the particle configuration, V_i = V0_i / Σ_j V0_j W_ij, by this fraction (the talk's
    fix for volume drift; 1 replaces J outright, 0 (default) turns it off, True means
    0.05). Off by default: J from F is exact for a column at rest, while the estimate is
    noisy on disordered particles (see the note in benchmarks/RESULTS.md). tension: allow negative pressure (set it for
    enclosed or periodic flows; leave it off for free-surface liquids)."""

    density: float
    bulk_modulus: float
    viscosity: float = 0.0
    bulk_viscosity: float = 0.0
    gamma: float = 7.0
    volume_correction: float = 0.0
    tension: bool = False

    def __post_init__(self):
        _validate.positive("density", self.density)
        _validate.positive("bulk_modulus", self.bulk_modulus)
        _validate.positive("viscosity", self.viscosity, allow_zero=True)
        _validate.positive("bulk_viscosity", self.bulk_viscosity, allow_zero=True)
        _validate.in_range("gamma", self.gamma, 1.0, 20.0)
        if self.volume_correction is True:
            object.__setattr__(self, "volume_correction", 0.05)
        elif self.volume_correction is False:
            object.__setattr__(self, "volume_correction", 0.0)
        _validate.in_range("volume_correction", self.volume_correction, 0.0, 1.0)
        _validate.boolean("tension", self.tension)

    @property
    def sound_speed(self) -> float:
        """√(K/ρ) (m/s), the core's."""
        return self.to_core().sound_speed()

    def to_core(self) -> "_core.MaterialParams":
        p = _core.MaterialParams()
        p.kind = _core.MaterialKind.Fluid
        p.density = float(self.density)
        p.bulk_modulus = float(self.bulk_modulus)
        p.gamma = float(self.gamma)
        p.volume_relaxation = float(self.volume_correction)
        p.tension = bool(self.tension)
        p.viscosity = float(self.viscosity)
        p.bulk_viscosity = float(self.bulk_viscosity)
        return p

    def describe(self) -> dict:
        return {"type": "Fluid", **asdict(self)}


@dataclass(frozen=True)
class NeoHookean:
    """Compressible Neo-Hookean solid, σ = (1/J)[μ(F Fᵀ − I) + λ log(J) I].

    density: ρ (kg/m³, > 0). youngs_modulus: E (Pa, > 0). poisson_ratio: ν in
    (−1, 0.5). viscosity, bulk_viscosity: optional Newtonian damping (Pa·s, ≥ 0).
    In 2D the model is plane strain (same Lamé parameters)."""

    density: float
    youngs_modulus: float
    poisson_ratio: float
    viscosity: float = 0.0
    bulk_viscosity: float = 0.0

    def __post_init__(self):
        _check_elastic(self)

    @property
    def mu(self) -> float:
        return _lame(self.youngs_modulus, self.poisson_ratio)[0]

    @property
    def lam(self) -> float:
        return _lame(self.youngs_modulus, self.poisson_ratio)[1]

    @property
    def sound_speed(self) -> float:
        """√((λ + 2μ)/ρ) (m/s), the core's."""
        return self.to_core().sound_speed()

    def to_core(self) -> "_core.MaterialParams":
        p = _core.MaterialParams()
        p.kind = _core.MaterialKind.NeoHookean
        p.density = float(self.density)
        p.mu = float(self.mu)
        p.lambda_ = float(self.lam)
        p.viscosity = float(self.viscosity)
        p.bulk_viscosity = float(self.bulk_viscosity)
        return p

    def describe(self) -> dict:
        return {"type": "NeoHookean", **asdict(self)}


def _check_elastic(m) -> None:
    """The checks every elastic solid shares (NeoHookean and the elastoplastic ones)."""
    _validate.positive("density", m.density)
    _validate.positive("youngs_modulus", m.youngs_modulus)
    _validate.in_range("poisson_ratio", m.poisson_ratio, -1.0, 0.5, lo_open=True, hi_open=True)
    _validate.positive("viscosity", m.viscosity, allow_zero=True)
    _validate.positive("bulk_viscosity", m.bulk_viscosity, allow_zero=True)


def _degrees_warning(name: str, value) -> None:
    """Angles are in degrees; a value below π/2 looks like radians (0.6 rad = 34.4°)."""
    v = float(value)
    if 0.0 < v < math.pi / 2:
        _validate.warn(f"{name}={value!r} is taken in degrees ({v:g}°, nearly frictionless); "
                       f"if you meant radians, pass {math.degrees(v):.4g}", stacklevel=5)


def _lame(E: float, nu: float) -> tuple[float, float]:
    return E / (2.0 * (1.0 + nu)), E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))


@dataclass(frozen=True)
class _Elastoplastic:
    """Shared fields of the elastoplastic materials (F = F_e F_p, return mapping on F_e).

    density: ρ (kg/m³, > 0). youngs_modulus: E (Pa, > 0). poisson_ratio: ν in (−1, 0.5).
    viscosity, bulk_viscosity: optional Newtonian part (Pa·s, ≥ 0). In 2D the models are
    plane strain with in-plane stress only."""

    density: float
    youngs_modulus: float
    poisson_ratio: float

    def _check_elastic(self):
        _check_elastic(self)

    @property
    def mu(self) -> float:
        return _lame(self.youngs_modulus, self.poisson_ratio)[0]

    @property
    def lam(self) -> float:
        return _lame(self.youngs_modulus, self.poisson_ratio)[1]

    @property
    def sound_speed(self) -> float:
        return self.to_core().sound_speed()

    def _core_base(self, kind) -> "_core.MaterialParams":
        p = _core.MaterialParams()
        p.kind = kind
        p.density = float(self.density)
        p.mu = float(self.mu)
        p.lambda_ = float(self.lam)
        p.viscosity = float(self.viscosity)
        p.bulk_viscosity = float(self.bulk_viscosity)
        return p

    def describe(self) -> dict:
        return {"type": type(self).__name__, **asdict(self)}


@dataclass(frozen=True)
class Snow(_Elastoplastic):
    """Snow of Stomakhin et al. 2013 (snow_stomakhin2013): fixed-corotated elasticity on F_e,
    singular values of F_e clamped to [1 − θc, 1 + θs], Lamé parameters hardened by
    exp(ξ (1 − J_p)) (clamped to [0.1, 5]).

    Defaults are the paper's: E = 1.4e5 Pa, ν = 0.2, θc = 2.5e-2 (critical compression,
    in (0, 1)), θs = 7.5e-3 (critical stretch, > 0), ξ = 10 (hardening, ≥ 0),
    ρ = 400 kg/m³."""

    density: float = 400.0
    youngs_modulus: float = 1.4e5
    poisson_ratio: float = 0.2
    theta_c: float = 2.5e-2
    theta_s: float = 7.5e-3
    hardening: float = 10.0
    viscosity: float = 0.0
    bulk_viscosity: float = 0.0

    def __post_init__(self):
        self._check_elastic()
        _validate.in_range("theta_c", self.theta_c, 0.0, 1.0, lo_open=True, hi_open=True)
        _validate.positive("theta_s", self.theta_s)
        _validate.in_range("hardening", self.hardening, 0.0, 100.0)

    def to_core(self) -> "_core.MaterialParams":
        p = self._core_base(_core.MaterialKind.Snow)
        p.theta_c, p.theta_s, p.hardening = float(self.theta_c), float(self.theta_s), float(self.hardening)
        return p


@dataclass(frozen=True)
class Sand(_Elastoplastic):
    """Granular material of Klár et al. 2016 (drucker_prager_klar2016): StVK on the Hencky
    strain of F_e, a Drucker–Prager cone chosen so that a sheared, non-dilatant layer slides
    with friction tan φ (α = tan φ/√2 in 2D, √2 tan φ/3 in 3D; see return_mapping.hpp), no
    tension beyond the cohesion, no dilatancy. Measured: sliding friction within 2–5 % of
    tan φ; a pile built quasi-statically (Simulation(damping=20)) stands within 6 % of φ
    (29.1° at φ = 30°, benchmarks/sand_repose.py); a heap stands up to about
    arcsin(tan φ) (33.6° at φ = 30°), but piles that formed in an undamped collapse
    settle lower (slumped 21–24°, poured 25° at φ = 30°: see the README's Limitations).

    friction_angle: φ in degrees, in (0, 90); the sliding friction angle. cohesion: c (Pa,
    ≥ 0); the cone's apex sits at mean stress c·cot φ. volume_correction: give back the
    volume gained while grains were apart before resisting compression (Tampubolon et al.
    2017). Defaults: ρ = 1600 kg/m³, E = 3.5e5 Pa (soft, for a large Δt; real sand is much
    stiffer), ν = 0.3, φ = 30°.

    Rate-dependent friction μ(I) (Jop, Forterre & Pouliquen 2006, Nature 441), off by
    default: give dynamic_friction_angle φ_2 (degrees, in (φ, 90)) and grain_diameter d
    (m, > 0); then the friction coefficient is μ(I) = tan φ + (tan φ_2 − tan φ) I/(I + I0)
    with the inertial number I = γ̇ d √(ρ/p) of the plastic shear rate γ̇ and the pressure
    p, so flowing sand is stronger than sand at rest and an avalanche stops sooner; the
    repose angle stays φ. inertial_number_i0: I0 (> 0; 0.279 for the glass beads of Jop et
    al., with φ = 20.9°, φ_2 = 32.8°, d = 0.5 mm). Steady flow down a slope of angle θ
    between φ and φ_2 then has Bagnold's profile u(z) = (2/3)(I_θ/d)√(g cos θ)
    (h^{3/2} − (h − z)^{3/2}) with I_θ = I0 (tan θ − tan φ)/(tan φ_2 − tan θ) (GDR MiDi
    2004; tests/test_plasticity.py checks it)."""

    density: float = 1600.0
    youngs_modulus: float = 3.5e5
    poisson_ratio: float = 0.3
    friction_angle: float = 30.0
    cohesion: float = 0.0
    volume_correction: bool = True
    viscosity: float = 0.0
    bulk_viscosity: float = 0.0
    dynamic_friction_angle: float | None = None
    grain_diameter: float | None = None
    inertial_number_i0: float = 0.279

    def __post_init__(self):
        self._check_elastic()
        _validate.in_range("friction_angle", self.friction_angle, 0.0, 90.0, lo_open=True,
                           hi_open=True)
        _degrees_warning("friction_angle", self.friction_angle)
        _validate.positive("cohesion", self.cohesion, allow_zero=True)
        _validate.boolean("volume_correction", self.volume_correction)
        if (self.dynamic_friction_angle is None) != (self.grain_diameter is None):
            raise ValueError("dynamic_friction_angle and grain_diameter go together (μ(I) "
                             f"friction needs both), got dynamic_friction_angle="
                             f"{self.dynamic_friction_angle!r}, grain_diameter={self.grain_diameter!r}")
        if self.dynamic_friction_angle is not None:
            _validate.in_range("dynamic_friction_angle", self.dynamic_friction_angle,
                               float(self.friction_angle), 90.0, lo_open=True, hi_open=True)
            _degrees_warning("dynamic_friction_angle", self.dynamic_friction_angle)
            _validate.positive("grain_diameter", self.grain_diameter)
        _validate.positive("inertial_number_i0", self.inertial_number_i0)

    def to_core(self) -> "_core.MaterialParams":
        p = self._core_base(_core.MaterialKind.Sand)
        p.friction_angle = math.radians(float(self.friction_angle))
        p.cohesion = float(self.cohesion)
        p.volume_correction = bool(self.volume_correction)
        # Without μ(I) the dynamic angle is the static one (what a mixture mixes).
        dyn = self.friction_angle if self.dynamic_friction_angle is None else self.dynamic_friction_angle
        p.friction_angle_dynamic = math.radians(float(dyn))
        p.grain_diameter = 0.0 if self.grain_diameter is None else float(self.grain_diameter)
        p.inertial_number_i0 = float(self.inertial_number_i0)
        return p


@dataclass(frozen=True)
class VonMises(_Elastoplastic):
    """Clay, dough and pastes: StVK on the Hencky strain of F_e with a von Mises yield
    surface ‖dev τ‖ ≤ √(2/3) σ_y, isochoric plastic flow.

    yield_stress: σ_y (Pa, > 0). plastic_viscosity: η (Pa·s, ≥ 0); 0 projects onto the
    surface at once (rate independent), η > 0 is Perzyna viscoplasticity (the excess stress
    relaxes over ~η/(2μ) s). viscosity: Newtonian part on top (a Bingham-like paste).
    Defaults: ρ = 1500 kg/m³, E = 2e5 Pa, ν = 0.3, σ_y = 2e3 Pa."""

    density: float = 1500.0
    youngs_modulus: float = 2e5
    poisson_ratio: float = 0.3
    yield_stress: float = 2e3
    plastic_viscosity: float = 0.0
    viscosity: float = 0.0
    bulk_viscosity: float = 0.0

    def __post_init__(self):
        self._check_elastic()
        _validate.positive("yield_stress", self.yield_stress)
        _validate.positive("plastic_viscosity", self.plastic_viscosity, allow_zero=True)

    def to_core(self) -> "_core.MaterialParams":
        p = self._core_base(_core.MaterialKind.VonMises)
        p.yield_stress = float(self.yield_stress)
        p.plastic_viscosity = float(self.plastic_viscosity)
        return p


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
        kinds = {type(m) for m in phases}
        solids = kinds - {Fluid}
        allowed = (Fluid, NeoHookean, _Elastoplastic)
        if (not all(issubclass(t, allowed) for t in kinds) or len(solids) > 1
                or (solids and Fluid in kinds and issubclass(next(iter(solids)), Snow))):
            raise ValueError("phases must be materials of one type (Fluid, NeoHookean, Snow, Sand "
                             "or VonMises), or Fluid phases with one of NeoHookean, Sand, VonMises; "
                             f"got {[type(m).__name__ for m in phases]}")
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
        return isinstance(self.kind_material, _Elastoplastic)

    @property
    def kind_material(self):
        """The phase whose kind the mixture has: the first solid phase, else phase 0."""
        return next((m for m in self.phases if not isinstance(m, Fluid)), self.phases[0])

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


PLASTIC = (Snow, Sand, VonMises)
Material = Fluid | NeoHookean | Snow | Sand | VonMises | Mixture
