#pragma once
// St. Venant–Kirchhoff elasticity on the Hencky strain ε = log σ (principal stretches σ of
// F_e = U Σ Vᵀ), the elastic part of the Sand and VonMises laws (Klár et al. 2016, §4.1):
// ψ = μ ‖ε‖² + λ/2 tr²ε, τ = U (2μ ε + λ tr(ε) I) Uᵀ.
#include <algorithm>
#include <cmath>

#include "mlsrk/materials/laws/elastic_law.hpp"
#include "mlsrk/materials/svd.hpp"

namespace mlsrk {

// Hencky strain log σ needs σ > 0: singular values of F_e below this floor (nearly
// degenerate or inverted F_e) are treated as this compression.
constexpr double kHenckyFloor = 1e-2;

template <int Dim>
inline Vec<Dim> hencky_strain(const Svd<Dim>& s, bool& floored) {
  Vec<Dim> eps;
  for (int k = 0; k < Dim; ++k) {
    eps[k] = std::log(std::max(s.sigma[k], kHenckyFloor));
    floored |= s.sigma[k] < kHenckyFloor;
  }
  return eps;
}
template <int Dim>
inline Vec<Dim> hencky_strain(const Svd<Dim>& s) {
  bool floored = false;
  return hencky_strain(s, floored);
}

// Not a law itself (no kind): the base of the laws on this elasticity, which add their
// return map and yield function.
struct HenckyStVK {
  static constexpr bool plastic = true;
  static constexpr bool flows = true;
  static constexpr bool fluid = false;
  static constexpr bool granular = false;
  static double stiffness(const MaterialParams& p) { return p.lambda + 2.0 * p.mu; }
  // Cauchy stress τ / (J_e J_rest).
  template <int Dim>
  static Mat<Dim> stress(const MaterialParams& p, const Mat<Dim>& F, double /*Jp*/, double J_rest) {
    const Svd<Dim> s = signed_svd(F);
    const Vec<Dim> eps = hencky_strain(s);
    Vec<Dim> diag = 2.0 * p.mu * eps;
    diag.array() += p.lambda * eps.sum();
    const Mat<Dim> tau = s.U * diag.asDiagonal() * s.U.transpose();
    return tau / (F.determinant() * J_rest);
  }
  template <int Dim>
  static double energy(const MaterialParams& p, const Mat<Dim>& F, double /*Jp*/) {
    const Vec<Dim> eps = hencky_strain(signed_svd(F));
    return p.mu * eps.squaredNorm() + 0.5 * p.lambda * eps.sum() * eps.sum();
  }
  static Lame tangent(const MaterialParams& p, double /*J*/, double /*Jp*/) { return {p.lambda, p.mu}; }

  // The strain trace tr ε and the deviatoric Kirchhoff stress norm ‖dev τ‖ = 2μ ‖ε̂‖ of F_e,
  // what the yield functions of the laws on this elasticity test.
  struct StrainInvariants {
    double trace, dev_tau_norm;
  };
  template <int Dim>
  static StrainInvariants invariants(const MaterialParams& p, const Mat<Dim>& Fe) {
    const Vec<Dim> eps = hencky_strain(signed_svd(Fe));
    const double t = eps.sum();
    return {t, 2.0 * p.mu * (eps.array() - t / Dim).matrix().norm()};
  }
};

}  // namespace mlsrk
