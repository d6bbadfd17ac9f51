"""Materials (DESIGN.md §3), in SI units. Each validates its parameters once, at
construction, and knows how to describe itself to the C++ core."""

from __future__ import annotations

from dataclasses import dataclass, asdict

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
        _validate.in_range("volume_correction", float(self.volume_correction), 0.0, 1.0)

    @property
    def sound_speed(self) -> float:
        return (self.bulk_modulus / self.density) ** 0.5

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
        _validate.positive("density", self.density)
        _validate.positive("youngs_modulus", self.youngs_modulus)
        _validate.in_range("poisson_ratio", self.poisson_ratio, -1.0, 0.5, lo_open=True,
                           hi_open=True)
        _validate.positive("viscosity", self.viscosity, allow_zero=True)
        _validate.positive("bulk_viscosity", self.bulk_viscosity, allow_zero=True)

    @property
    def mu(self) -> float:
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def lam(self) -> float:
        nu = self.poisson_ratio
        return self.youngs_modulus * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))

    @property
    def sound_speed(self) -> float:
        return ((self.lam + 2.0 * self.mu) / self.density) ** 0.5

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


Material = Fluid | NeoHookean
