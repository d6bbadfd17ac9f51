#pragma once
// Axis-aligned box with optional periodic axes. Displacements between points use the
// minimum-image convention along periodic axes.
#include <array>
#include <cmath>

#include "mlsrk/core/types.hpp"

namespace mlsrk {

template <int Dim>
struct PeriodicBox {
  Vec<Dim> lo = Vec<Dim>::Zero();
  Vec<Dim> hi = Vec<Dim>::Ones();
  std::array<bool, Dim> periodic{};  // all false: no wrapping at all

  bool any_periodic() const {
    for (bool p : periodic)
      if (p) return true;
    return false;
  }
  double length(int k) const { return hi[k] - lo[k]; }

  // Minimum-image displacement d = to − from.
  Vec<Dim> displacement(const Vec<Dim>& from, const Vec<Dim>& to) const {
    Vec<Dim> d = to - from;
    for (int k = 0; k < Dim; ++k)
      if (periodic[k]) {
        const double L = length(k);
        d[k] -= L * std::nearbyint(d[k] / L);
      }
    return d;
  }

  // Maps a point into [lo, hi) along periodic axes; other axes are untouched.
  Vec<Dim> wrap(Vec<Dim> x) const {
    for (int k = 0; k < Dim; ++k)
      if (periodic[k]) {
        const double L = length(k);
        x[k] -= L * std::floor((x[k] - lo[k]) / L);
        if (x[k] >= hi[k]) x[k] = lo[k];  // round-off at the upper face
      }
    return x;
  }
};

}  // namespace mlsrk
