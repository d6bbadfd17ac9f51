// Cahn–Hilliard passes (phase_field.hpp) through the solver, 2D and 3D, on jittered
// kinematic particles (a static set) with walls (mirror ghosts) or periodic axes, K = 2..4:
//  - the phase amounts Σ_i V0_i c_ik are conserved to round-off;
//  - Σ_k c_ik = 1 to round-off and c stays in [0, 1];
//  - the discrete free energy E_h never increases (explicit steps below the limit);
//  - RKL2 super-steps are close to a fine explicit reference;
//  - everything stays finite.
#include <cstdio>
#include <random>

#include "check.hpp"
#include "mlsrk/time_stepping/solver.hpp"

using namespace mlsrk;
using mlsrk::test::format;
using mlsrk::test::ScopedContext;

template <int Dim>
Solver<Dim> make(bool periodic, int K, PhaseIntegrator integrator, unsigned seed, bool smooth = false) {
  SolverParams sp;
  const int m = Dim == 2 ? 14 : 7;
  sp.spacing = 1.0 / m;
  PeriodicBox<Dim> box;
  box.lo.setZero();
  box.hi.setOnes();
  for (int k = 0; k < Dim; ++k) box.periodic[k] = periodic;
  Solver<Dim> s(sp, box, Vec<Dim>::Zero());
  s.set_walls(!periodic, Contact::Slip, 0.0);
  MaterialParams water;
  water.bulk_modulus = 1e5;
  const int phase = s.add_material(water);
  MaterialParams mix = water;
  mix.phases = K;
  for (int k = 0; k < K; ++k) mix.phase_material[k] = phase;
  const int material = s.add_material(mix);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), u(0.05, 1.0);
  std::vector<Vec<Dim>> x, vel;
  std::vector<double> V;
  std::vector<Concentration> c;
  const int total = Dim == 2 ? m * m : m * m * m;
  for (int id = 0; id < total; ++id) {
    Vec<Dim> p;
    int rest = id;
    for (int k = 0; k < Dim; ++k) {
      p[k] = ((rest % m) + 0.5 + jitter(rng)) * sp.spacing;
      rest /= m;
    }
    x.push_back(p);
    vel.push_back(Vec<Dim>::Zero());
    V.push_back(std::pow(sp.spacing, Dim));
    Concentration ci = Concentration::Zero();
    for (int k = 0; k < K; ++k) ci[k] = u(rng);
    if (smooth) {  // a resolved wave: c_0 = ½ + 0.3 sin(2πx) cos(2πy)
      ci.setZero();
      ci[0] = 0.5 + 0.3 * std::sin(2 * M_PI * p[0]) * std::cos(2 * M_PI * p[1]);
      ci[1] = 1.0 - ci[0];
    }
    c.push_back(ci / ci.sum());
  }
  s.add_particles(x, V, vel, material, true, c);
  PhaseFieldParams pf;
  pf.enabled = true;
  pf.phases = K;
  pf.kappa = 2e-3;
  pf.mobility = 1.0;
  pf.mobility_model = Mobility::Constant;
  pf.integrator = integrator;
  // The accuracy comparison needs a well-conditioned flow: inside the double well's
  // spinodal, differences grow like e^{t/(4κ/L)} and trajectories part for any scheme.
  if (smooth) pf.free_energy = FreeEnergy::Quadratic;
  s.set_phase_field(pf);
  return s;
}

template <int Dim>
Concentration amounts(const Solver<Dim>& s) {
  Concentration a = Concentration::Zero();
  for (Index i = 0; i < s.particles().size(); ++i) a += s.particles().V0[i] * s.particles().c[i];
  return a;
}

template <int Dim>
void conservation(bool periodic, int K) {
  ScopedContext ctx(format("dim=%d periodic=%d K=%d", Dim, periodic ? 1 : 0, K));
  Solver<Dim> s = make<Dim>(periodic, K, PhaseIntegrator::Rkl2, 3 + K);
  const Concentration a0 = amounts(s);
  double e_prev = s.phase_field_energy();
  bool monotone = true;
  for (int step = 0; step < 10; ++step) {
    s.step(2e-3);
    const double e = s.phase_field_energy();
    monotone = monotone && e <= e_prev * (1.0 + 1e-12);
    e_prev = e;
  }
  CHECK(monotone);
  const Concentration a = amounts(s);
  for (int k = 0; k < K; ++k) CHECK_NEAR(a[k], a0[k], 1e-14);
  double worst_sum = 0.0, lo = 1.0, hi = 0.0;
  bool finite = true;
  for (const auto& ci : s.particles().c) {
    worst_sum = std::max(worst_sum, std::abs(ci.sum() - 1.0));
    lo = std::min(lo, ci.head(K).minCoeff());
    hi = std::max(hi, ci.head(K).maxCoeff());
    finite = finite && ci.allFinite();
  }
  CHECK(finite);
  CHECK_NEAR(worst_sum, 0.0, 1e-12);
  CHECK(lo >= -1e-12);
  CHECK(hi <= 1.0 + 1e-12);
}

template <int Dim>
double max_diff(const Solver<Dim>& a, const Solver<Dim>& b) {
  // Storage is reordered every 50 steps: match particles by id.
  const Index n = a.particles().size();
  std::vector<Index> where(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) where[b.particles().id[i]] = i;
  double diff = 0.0;
  for (Index i = 0; i < n; ++i)
    diff = std::max(diff, (a.particles().c[i] - b.particles().c[where[a.particles().id[i]]]).cwiseAbs().maxCoeff());
  return diff;
}

template <int Dim>
void rkl2_against_fine_euler() {
  // Miscible (quadratic) energy, a resolved wave. Reference: Euler in steps of 0.2 ms,
  // below its limit (~1.2 ms here). With 5 ms steps RKL2 (a few stages) must be within
  // 2e-2 and at least as close as Euler substepped at its limit (measured: 5.3e-3 vs
  // 1.3e-2 in 2D, 1.1e-2 vs 2.5e-2 in 3D; the jittered set gives even a smooth field
  // components on stiff modes, whose fast initial decay both schemes miss).
  ScopedContext ctx(format("dim=%d rkl2 vs euler", Dim));
  Solver<Dim> ref = make<Dim>(true, 2, PhaseIntegrator::Euler, 11, true);
  Solver<Dim> euler = make<Dim>(true, 2, PhaseIntegrator::Euler, 11, true);
  Solver<Dim> rkl2 = make<Dim>(true, 2, PhaseIntegrator::Rkl2, 11, true);
  for (int step = 0; step < 100; ++step) ref.step(2e-4);
  for (int step = 0; step < 4; ++step) {
    euler.step(5e-3);
    rkl2.step(5e-3);
  }
  const double e_rkl2 = max_diff(rkl2, ref), e_euler = max_diff(euler, ref);
  std::printf("dim=%d, t = 20 ms: max |c - c_ref| RKL2 %.2e, Euler at its limit %.2e\n", Dim, e_rkl2, e_euler);
  CHECK(e_rkl2 < 2e-2);
  CHECK(e_rkl2 <= e_euler);
}

int main() {
  conservation<2>(true, 2);
  conservation<2>(false, 3);
  conservation<2>(false, 4);
  conservation<3>(false, 2);
  conservation<3>(true, 3);
  rkl2_against_fine_euler<2>();
  rkl2_against_fine_euler<3>();
  return mlsrk::test::report("test_phase_field");
}
