#pragma once
// Concentration-dependent material parameters (docs/design.md §8). A mixture material lists up
// to kMaxPhases phase materials of one kind; a particle's parameters are mixed from them
// with its concentrations c (volume fractions, Σ c = 1):
//   Linear     q = Σ c_k q_k             (Voigt; the default)
//   Geometric  q = Π q_k^{c_k}           (log-linear, the usual rule for viscosities)
//   Harmonic   q = 1 / Σ (c_k / q_k)     (Reuss; a soft phase dominates)
// applied to density, bulk modulus, μ, λ, viscosities. Yield parameters (θc, θs, friction
// angle and μ(I)'s dynamic angle, cohesion, yield stress, plastic viscosity) are mixed with
// their own rule (yield_rule, default the same), then
// blended with phase 0's by s = smoothstep((1 − c_0 − threshold) / width): phase 0 is the
// dry/strong phase, and a particle keeps its strength until the other phases pass the
// threshold (wet sand or wet paper is weaker). threshold < 0: s = 1 (plain mixing).
// Hardening ξ, γ, μ(I)'s grain diameter and I0, and flags come from phase 0 (a phase
// without μ(I) carries its static angle as the dynamic one, so mixing keeps φ_2 ≥ φ). Zero-valued parameters (e.g. no viscosity)
// are mixed as zero under Geometric/Harmonic when any phase has zero.
// Phases may be Fluid materials next to materials of one solid kind (NeoHookean, Sand,
// VonMises): the mixture then has the solid kind and a fluid phase enters it as the same
// kind with no shear modulus, λ = its bulk modulus K (so p = −K log J for small strain,
// the Tait EOS to first order), no yield strength (friction angle, cohesion, yield stress
// 0) and its viscosities: the talk's unified model, where a dissolving solid is a
// particle whose parameters slide toward the fluid's.
#include <algorithm>
#include <cmath>
#include <vector>

#include "mlsrk/materials/material.hpp"

namespace mlsrk {

using Concentration = Eigen::Matrix<double, kMaxPhases, 1>;

namespace detail {
inline double mix_value(MixRule rule, const double* q, const double* c, int k) {
  double out = 0.0;
  switch (rule) {
    case MixRule::Linear:
      for (int j = 0; j < k; ++j) out += c[j] * q[j];
      return out;
    case MixRule::Geometric:
      for (int j = 0; j < k; ++j) {
        if (c[j] <= 0.0) continue;
        if (q[j] <= 0.0) return 0.0;
        out += c[j] * std::log(q[j]);
      }
      return std::exp(out);
    case MixRule::Harmonic:
      for (int j = 0; j < k; ++j) {
        if (c[j] <= 0.0) continue;
        if (q[j] <= 0.0) return 0.0;
        out += c[j] / q[j];
      }
      return out > 0.0 ? 1.0 / out : 0.0;
  }
  return out;
}
}  // namespace detail

// Phase material m seen as a phase of a mixture of kind `kind` (see the header comment).
inline MaterialParams phase_as(const MaterialParams& m, MaterialKind kind) {
  if (m.kind == kind || !m.fluid()) return m;
  MaterialParams out = m;
  out.kind = kind;
  out.mu = 0.0;
  out.lambda = m.bulk_modulus;
  out.friction_angle = 0.0;
  out.friction_angle_dynamic = 0.0;
  out.cohesion = 0.0;
  out.yield_stress = 0.0;
  out.plastic_viscosity = 0.0;
  return out;
}

// Yield-parameter blend factor s in [0, 1] (see the header comment).
inline double yield_blend(const MaterialParams& mix, const Concentration& c) {
  if (mix.yield_threshold < 0.0) return 1.0;
  const double x = std::clamp((1.0 - c[0] - mix.yield_threshold) / mix.yield_width, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// Parameters of a particle of mixture `mix` with concentrations c; `materials` is the
// solver's list that mix.phase_material indexes.
inline MaterialParams mix_params(const MaterialParams& mix, const std::vector<MaterialParams>& materials,
                                 const Concentration& c) {
  const int k = mix.phases;
  // Phases of the mixture's kind are read in place; only a Fluid phase of a solid mixture
  // is converted (phase_as), into a local copy.
  MaterialParams converted[kMaxPhases];
  const MaterialParams* ph[kMaxPhases];
  for (int j = 0; j < k; ++j) {
    const MaterialParams& m = materials[mix.phase_material[j]];
    if (m.kind == mix.kind) {
      ph[j] = &m;
    } else {
      converted[j] = phase_as(m, mix.kind);
      ph[j] = &converted[j];
    }
  }
  const MaterialParams& base = *ph[0];
  MaterialParams out = base;
  out.phases = 0;
  double w[kMaxPhases] = {0.0, 0.0, 0.0, 0.0}, q[kMaxPhases];
  // Renormalize: prescribed c may carry round-off.
  double sum = 0.0;
  for (int j = 0; j < k; ++j) sum += std::max(c[j], 0.0);
  for (int j = 0; j < k; ++j) w[j] = sum > 0.0 ? std::max(c[j], 0.0) / sum : (j == 0 ? 1.0 : 0.0);
  auto mixed = [&](double MaterialParams::*field, MixRule rule) {
    for (int j = 0; j < k; ++j) q[j] = ph[j]->*field;
    return detail::mix_value(rule, q, w, k);
  };
  // Rest density mixes linearly in volume fractions whatever the rule (mass is additive).
  out.density = mixed(&MaterialParams::density, MixRule::Linear);
  for (auto f : {&MaterialParams::bulk_modulus, &MaterialParams::mu, &MaterialParams::lambda,
                 &MaterialParams::viscosity, &MaterialParams::bulk_viscosity})
    out.*f = mixed(f, mix.rule);
  const double s = yield_blend(mix, Concentration(w[0], w[1], w[2], w[3]));
  for (auto f : {&MaterialParams::theta_c, &MaterialParams::theta_s, &MaterialParams::friction_angle,
                 &MaterialParams::friction_angle_dynamic, &MaterialParams::cohesion,
                 &MaterialParams::yield_stress,
                 &MaterialParams::plastic_viscosity})
    out.*f = (1.0 - s) * (base.*f) + s * mixed(f, mix.yield_rule);
  return out;
}

}  // namespace mlsrk
