#pragma once
// Snow: snow_stomakhin2013 (Stomakhin et al., "A material point method for snow
// simulation", SIGGRAPH 2013). Fixed-corotated elasticity on F_e, the singular values of
// F_e clamped to [1 − θc, 1 + θs] (the rest goes into F_p), and hardening: μ, λ scaled by
// exp(ξ(1 − J_p)).
#include <algorithm>
#include <cmath>

#include "mlsrk/materials/laws/hencky_stvk.hpp"  // kHenckyFloor
#include "mlsrk/materials/svd.hpp"

namespace mlsrk {

// The hardening factor exp(ξ (1 − J_p)) is clamped to [kSnowHardMin, kSnowHardMax] so
// that compacted snow does not become arbitrarily stiff (Δt) and torn snow keeps some
// strength, as in common MPM snow codes (e.g. taichi's mpm128).
constexpr double kSnowHardMin = 0.1, kSnowHardMax = 5.0;

inline double snow_hardening(const MaterialParams& p, double Jp) {
  return std::clamp(std::exp(p.hardening * (1.0 - Jp)), kSnowHardMin, kSnowHardMax);
}

struct SnowStomakhin2013 {
  static constexpr MaterialKind kind = MaterialKind::Snow;
  static constexpr bool plastic = true;
  static constexpr bool flows = true;
  static constexpr bool fluid = false;
  static constexpr bool granular = false;
  // Hardened snow is stiffer by up to kSnowHardMax.
  static double stiffness(const MaterialParams& p) { return (p.lambda + 2.0 * p.mu) * kSnowHardMax; }

  // Fixed corotated (Stomakhin 2012/2013): P = 2μ(F − R) + λ(J − 1) J F^{−T},
  // τ = P Fᵀ = 2μ(F − R)Fᵀ + λ(J − 1) J I, with R = U Vᵀ; σ = τ / (J_e J_rest).
  template <int Dim>
  static Mat<Dim> stress(const MaterialParams& p, const Mat<Dim>& F, double Jp, double J_rest) {
    const Svd<Dim> s = signed_svd(F);
    const double h = snow_hardening(p, Jp);
    const double J = s.sigma.prod();
    Vec<Dim> diag;
    for (int k = 0; k < Dim; ++k) diag[k] = 2.0 * p.mu * h * (s.sigma[k] - 1.0) * s.sigma[k];
    diag.array() += p.lambda * h * (J - 1.0) * J;
    const Mat<Dim> tau = s.U * diag.asDiagonal() * s.U.transpose();
    return tau / (F.determinant() * J_rest);
  }
  template <int Dim>
  static double energy(const MaterialParams& p, const Mat<Dim>& F, double Jp) {
    const Svd<Dim> s = signed_svd(F);
    const double h = snow_hardening(p, Jp), J = s.sigma.prod();
    return h * (p.mu * (s.sigma.array() - 1.0).square().sum() + 0.5 * p.lambda * (J - 1.0) * (J - 1.0));
  }
  static Lame tangent(const MaterialParams& p, double /*J*/, double Jp) {
    const double h = snow_hardening(p, Jp);
    return {h * p.lambda, h * p.mu};
  }

  // Clamp the singular values of F_e to [1 − θc, 1 + θs]; F_p^{n+1} = V Σ_clamped^{-1} Σ
  // Vᵀ F_p^n, so J_p ← J_p Π σ / Π σ_clamped. An inverted F_e (σ_d < 0) is clamped to
  // 1 − θc like any compression; its volume ratio in the J_p update is floored at
  // kHenckyFloor^d so that J_p stays positive.
  template <int Dim>
  static void return_map(const MaterialParams& p, double /*dt*/, Mat<Dim>& Fe, double& Jp) {
    const Svd<Dim> s = signed_svd(Fe);
    Vec<Dim> c;
    bool changed = false;
    for (int k = 0; k < Dim; ++k) {
      c[k] = std::clamp(s.sigma[k], 1.0 - p.theta_c, 1.0 + p.theta_s);
      changed |= c[k] != s.sigma[k];
    }
    if (!changed) return;
    double J_trial = s.sigma.prod();
    J_trial = std::max(J_trial, std::pow(kHenckyFloor, Dim));
    Jp *= J_trial / c.prod();
    Fe = svd_compose(s, c);
  }
  // Max over k of the clamp violation of σ_k.
  template <int Dim>
  static double yield_function(const MaterialParams& p, const Mat<Dim>& Fe) {
    const Svd<Dim> s = signed_svd(Fe);
    double f = -1e300;
    for (int k = 0; k < Dim; ++k)
      f = std::max({f, (1.0 - p.theta_c) - s.sigma[k], s.sigma[k] - (1.0 + p.theta_s)});
    return f;
  }
};

}  // namespace mlsrk
