"""mlsrk.PhaseField: Cahn–Hilliard evolution of the particles' concentrations
(docs/design.md §10; the equations and discretization are in
cpp/include/mlsrk/phase_field/phase_field.hpp)."""

from __future__ import annotations

import math
from dataclasses import dataclass, asdict

from . import _core, _validate
from .materials import MAX_PHASES

_FREE_ENERGY = {"double_well": "DoubleWell", "quadratic": "Quadratic"}
_MOBILITY = {"constant": "Constant", "degenerate": "Degenerate"}
_INTEGRATOR = {"euler": "Euler", "rkl2": "Rkl2"}


@dataclass(frozen=True)
class PhaseField:
    """Cahn–Hilliard phase evolution of the concentrations c (k phases, Σ c = 1):
    ∂c_k/∂t = ∇·(L ∇μ_k), μ_k = f'(c_k) − κ ∇²c_k − β (β keeps Σ c = 1).

    kappa: gradient coefficient κ (J/m, > 0). barrier: A (Pa, > 0). free_energy:
    "double_well" f = A c²(1 − c)² (immiscible phases; a flat interface relaxes to
    c = ½[1 + tanh(x/ℓ)] with width ℓ = √(2κ/A), see interface_width), or "quadratic"
    f = (A/2) c² (miscible phases: they mix by diffusion with coefficient L·A).
    mobility: L0 (m²/(Pa·s), > 0). mobility_model: "degenerate" L = L0 (1 − Σ c²)/2
    (= L0 c(1 − c) for two phases; nothing moves through a pure phase) or "constant"
    L = L0. mobility_floor: in [0, 0.5], lower bound of (1 − Σ c²)/2 for the degenerate
    model (a sharp start c ∈ {0, 1} needs one, or nothing evolves). phases: 2 to 4
    (default: the largest phase count of the scene's mixtures, at least 2).
    integrator: "rkl2" (default; second-order Runge–Kutta–Legendre super-steps, cost
    growing like √Δt instead of Δt) or "euler" (plain explicit update, substepped to the
    stability limit Δt ≈ Δx⁴/(Lκ)). stabilization: σ ≥ 0 of the penalty on modes that
    nodal integration cannot see (zigzag; 0 turns it off and lets interfaces sharpen onto
    the lattice). safety: fraction in (0, 1] of the estimated forward-Euler limit used.

    Choosing parameters: resolve an interface with ℓ = √(2κ/A) ≥ 3Δx (at 1.6Δx the tanh
    profile is off by 0.12 in c, at 3.2Δx by 0.014; benchmarks/phase_field.py). A flat
    interface relaxes in about ℓ²/(L A); a miscible phase spreads over √(D t) with
    D = L·A. The explicit limit is about Δx⁴/(L κ) (or Δx²/(L A) when the diffusion term
    dominates): RKL2 covers ~s²/4 limits with s stages; sim.phase_field_stats()["euler_dt"]
    gives the limit on the current particles.

    Every particle takes part: concentrations move through particles of any material
    (only Mixture materials read them). Σ_i V0_i c_i (V0_i the rest volume) is conserved
    to round-off, also while particles move; c is kept in [0, 1] by a clip whose moved
    amount is given back where the phases mix (sim.phase_field_stats()["clipped"])."""

    kappa: float
    mobility: float
    barrier: float = 1.0
    free_energy: str = "double_well"
    mobility_model: str = "degenerate"
    mobility_floor: float = 0.0
    phases: int | None = None
    integrator: str = "rkl2"
    stabilization: float = 1.0
    safety: float = 0.45

    def __post_init__(self):
        _validate.positive("kappa", self.kappa)
        _validate.positive("mobility", self.mobility)
        _validate.positive("barrier", self.barrier)
        for name, table in (("free_energy", _FREE_ENERGY), ("mobility_model", _MOBILITY),
                            ("integrator", _INTEGRATOR)):
            if getattr(self, name) not in table:
                raise ValueError(f"{name} must be one of {sorted(table)}, got {getattr(self, name)!r}")
        _validate.in_range("mobility_floor", self.mobility_floor, 0.0, 0.5)
        if self.phases is not None and (int(self.phases) != self.phases or not 2 <= self.phases <= MAX_PHASES):
            raise ValueError(f"phases must be an integer in [2, {MAX_PHASES}], got {self.phases!r}")
        _validate.in_range("stabilization", self.stabilization, 0.0, 100.0)
        _validate.in_range("safety", self.safety, 0.0, 1.0, lo_open=True)

    @property
    def interface_width(self) -> float:
        """ℓ = √(2κ/A) (m) of the double well's profile c = ½[1 + tanh(x/ℓ)]."""
        return math.sqrt(2.0 * self.kappa / self.barrier)

    def to_core(self, phases: int) -> "_core.PhaseFieldParams":
        p = _core.PhaseFieldParams()
        p.enabled = True
        p.phases = int(phases)
        p.kappa = float(self.kappa)
        p.barrier = float(self.barrier)
        p.mobility = float(self.mobility)
        p.mobility_floor = float(self.mobility_floor)
        p.free_energy = getattr(_core.FreeEnergy, _FREE_ENERGY[self.free_energy])
        p.mobility_model = getattr(_core.Mobility, _MOBILITY[self.mobility_model])
        p.integrator = getattr(_core.PhaseIntegrator, _INTEGRATOR[self.integrator])
        p.stabilization = float(self.stabilization)
        p.safety = float(self.safety)
        return p

    def describe(self) -> dict:
        return {"type": "PhaseField", **asdict(self)}


PhaseField.__init__ = _validate.checked_keywords(PhaseField.__init__)  # misspelt keywords name the allowed ones
