#pragma once
// Test particle sets: the m^Dim square lattice of spacing dx, each point jittered by a
// uniform ±jitter·dx per axis (seeded), with volumes dx^Dim.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "mlsrk/core/types.hpp"

namespace mlsrk::test {

template <int Dim>
struct ParticleSet {
  std::vector<Vec<Dim>> x;
  std::vector<double> V;
};

template <int Dim>
ParticleSet<Dim> jittered_lattice(int m, double dx, double jitter, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  ParticleSet<Dim> s;
  int total = 1;
  for (int k = 0; k < Dim; ++k) total *= m;
  for (int idx = 0; idx < total; ++idx) {
    Vec<Dim> p;
    int rest = idx;
    for (int k = 0; k < Dim; ++k) {
      p[k] = dx * ((rest % m) + u(rng));
      rest /= m;
    }
    s.x.push_back(p);
    s.V.push_back(std::pow(dx, Dim));
  }
  return s;
}

}  // namespace mlsrk::test
