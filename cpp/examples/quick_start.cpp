// The README's C++ quick start: the same scene as the Python one (a water column and a
// rubber block in a 2D tank), stepped with mlsrk::Solver directly. Built and run by ctest
// (cpp/examples/CMakeLists.txt) so that it never rots.
#include <cmath>
#include <cstdio>
#include <vector>

#include "mlsrk/time_stepping/solver.hpp"

int main() {
  using namespace mlsrk;
  SolverParams params;
  params.spacing = 0.02;  // Δx (m)
  PeriodicBox<2> tank;
  tank.lo = Vec<2>(0.0, 0.0);
  tank.hi = Vec<2>(1.0, 0.6);
  Solver<2> sim(params, tank, Vec<2>(0.0, -9.81));
  sim.set_walls(true, Contact::Separate, 0.0);

  MaterialParams water;  // Tait fluid, c = 28 m/s
  water.kind = MaterialKind::Fluid;
  water.density = 1000.0;
  water.bulk_modulus = 1000.0 * 28.0 * 28.0;
  MaterialParams rubber;  // Neo-Hookean, E = 2e5 Pa, ν = 0.3
  rubber.kind = MaterialKind::NeoHookean;
  rubber.density = 500.0;
  const double E = 2e5, nu = 0.3;
  rubber.mu = E / (2.0 * (1.0 + nu));
  rubber.lambda = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
  const int w = sim.add_material(water), r = sim.add_material(rubber);

  // Particles on the lattice of side Δx inside two boxes.
  auto fill = [&](Vec<2> lo, Vec<2> hi, int material) {
    std::vector<Vec<2>> x, u;
    std::vector<double> V;
    const double h = params.spacing;
    for (double px = lo[0] + 0.5 * h; px < hi[0]; px += h)
      for (double py = lo[1] + 0.5 * h; py < hi[1]; py += h) {
        x.emplace_back(px, py);
        u.emplace_back(0.0, 0.0);
        V.push_back(h * h);
      }
    sim.add_particles(x, V, u, material);
  };
  fill(Vec<2>(0.0, 0.0), Vec<2>(0.25, 0.4), w);
  fill(Vec<2>(0.6, 0.0), Vec<2>(0.7, 0.12), r);

  const Index steps = sim.advance(0.2);  // adaptive steps to t = 0.2 s
  double front = 0.0;
  for (Index i = 0; i < sim.particles().size(); ++i)
    if (sim.particles().material[i] == w) front = std::max(front, sim.particles().x[i][0]);
  std::printf("%lld particles, %lld steps to t = %.3f s, water front at x = %.3f m\n",
              static_cast<long long>(sim.particles().size()), static_cast<long long>(steps),
              sim.time(), front);
  for (int p = 0; p < kPassCount; ++p) std::printf("  %-12s %.3f s\n", pass_name(p), sim.timings()[p]);
  // The surge has left the column (0.25 m) and the state is finite.
  return front > 0.3 && std::isfinite(front) ? 0 : 1;
}
