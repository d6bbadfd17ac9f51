#pragma once
// Starting fluid at rest in hydrostatic equilibrium under gravity, which saves the
// acoustic transient of a column released from p = 0: p = p_s + ρ|g|(h_top − h), h the
// height against gravity, h_top half a spacing above the body's highest particle and p_s
// the weight per area of the fluid lying on the body (0 for a free surface; the Python
// layer sums it, Simulation.set_hydrostatic); J from the
// equation of state (fluid_J_at_pressure). With the Galerkin pressure J is carried in F;
// with the number-density pressure (docs/design.md §5.1) J is a function of the
// positions, so the body is compressed along gravity instead.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "mlsrk/core/particles.hpp"
#include "mlsrk/materials/material.hpp"

namespace mlsrk {

// F = J(p)^{1/d} I for the particles `rows` (storage rows) of fluid material m.
template <int Dim>
void set_hydrostatic(ParticleData<Dim>& p, const std::vector<Index>& rows, const MaterialParams& m,
                     const Vec<Dim>& gravity, double spacing, double surface_pressure = 0.0) {
  const double gn = gravity.norm();
  if (gn == 0.0 || rows.empty()) return;
  const Vec<Dim> up = -gravity / gn;
  double top = -std::numeric_limits<double>::infinity();
  for (Index r : rows) top = std::max(top, p.x[r].dot(up));
  for (Index r : rows) {
    const double pressure = surface_pressure + m.density * gn * (top + 0.5 * spacing - p.x[r].dot(up));
    const double J = fluid_J_at_pressure(m, pressure);
    p.F[r] = std::pow(J, 1.0 / Dim) * Mat<Dim>::Identity();
  }
}

namespace detail {
// Linear interpolation of (xs, ys) at x, clamped at the ends (as numpy.interp).
inline double interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (x <= xs.front()) return ys.front();
  if (x >= xs.back()) return ys.back();
  const size_t j = static_cast<size_t>(std::upper_bound(xs.begin(), xs.end(), x) - xs.begin()) - 1;
  const double slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j]);
  return slope * (x - xs[j]) + ys[j];
}
}  // namespace detail

// For the number-density pressure: each particle moves along gravity, h → h_0 + ∫ J_geo dh,
// so that its number-density J is the hydrostatic one. The number density answers a
// compression δ of the lattice with κ δ (number_density.hpp, number_density_constants), so
// the geometric compression is 1 − J_geo = (1 − J)/κ. J_geo(h) is integrated by trapezoids
// on 2001 heights; F starts at the hydrostatic J too (the rate form of the free-surface rows).
template <int Dim>
void compress_hydrostatic(ParticleData<Dim>& p, const std::vector<Index>& rows,
                          const MaterialParams& m, const Vec<Dim>& gravity, double spacing,
                          double kappa, double surface_pressure = 0.0) {
  const double gn = gravity.norm();
  if (gn == 0.0 || rows.empty()) return;
  const Vec<Dim> up = -gravity / gn;
  std::vector<double> h(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) h[k] = p.x[rows[k]].dot(up);
  const double top = *std::max_element(h.begin(), h.end()) + 0.5 * spacing;
  const double bottom = *std::min_element(h.begin(), h.end()) - 0.5 * spacing;
  constexpr int kSamples = 2001;
  std::vector<double> s(kSamples), J(kSamples), height(kSamples, 0.0);
  const double step = (top - bottom) / (kSamples - 1);
  for (int i = 0; i < kSamples; ++i) s[i] = i * step + bottom;
  s.back() = top;
  std::vector<double> J_geo(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    J[i] = fluid_J_at_pressure(m, surface_pressure + m.density * gn * (top - s[i]));
    J_geo[i] = 1.0 - (1.0 - J[i]) / kappa;
  }
  for (int i = 1; i < kSamples; ++i)
    height[i] = height[i - 1] + 0.5 * (J_geo[i] + J_geo[i - 1]) * (s[i] - s[i - 1]);
  for (size_t k = 0; k < rows.size(); ++k) {
    const Index r = rows[k];
    const double h_new = bottom + detail::interpolate(s, height, h[k]);
    p.x[r] += (h_new - h[k]) * up;
    p.F[r] = std::pow(detail::interpolate(s, J, h[k]), 1.0 / Dim) * Mat<Dim>::Identity();
  }
}

}  // namespace mlsrk
