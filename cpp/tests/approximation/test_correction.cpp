// MLSRK correction (docs/design.md §1): b solves M b = e0 for an independently assembled M,
// ∂b matches central finite differences of b (also where the conditioning guard acts),
// and the shape functions built from b, ∂b satisfy the consistency identities.
#include "mlsrk/approximation/correction.hpp"

#include <random>
#include <vector>

#include "check.hpp"
#include "lattice.hpp"

using namespace mlsrk;
using mlsrk::test::ScopedContext;
using mlsrk::test::format;
using mlsrk::test::jittered_lattice;
using mlsrk::test::ParticleSet;

namespace {

// b, ∂b at xq by correct_at over all particles (those outside the support have Φ = 0).
template <int Dim>
bool correct(const CorrectionParams& p, const ParticleSet<Dim>& s, const Vec<Dim>& xq,
             BasisVec<Dim>& b, BasisJac<Dim>& db) {
  auto for_each = [&](auto&& g) {
    for (size_t i = 0; i < s.x.size(); ++i) g(Vec<Dim>((s.x[i] - xq) / p.a), s.V[i]);
  };
  return correct_at<Dim>(p, for_each, b, db);
}

// Moment matrix assembled here from its definition, M = Σ h hᵀ Φ V + ε a^d diag(0, 1..1).
template <int Dim>
MomentMat<Dim> moment_matrix(const CorrectionParams& p, const ParticleSet<Dim>& s,
                             const Vec<Dim>& xq) {
  MomentMat<Dim> M = MomentMat<Dim>::Zero();
  for (size_t i = 0; i < s.x.size(); ++i) {
    const Vec<Dim> r = (s.x[i] - xq) / p.a;
    double phi = 1.0;
    for (int k = 0; k < Dim; ++k) phi *= bspline3(r[k]);
    BasisVec<Dim> h;
    h << 1.0, r;
    M += h * h.transpose() * phi * s.V[i];
  }
  for (int k = 1; k <= Dim; ++k) M(k, k) += p.regularization * std::pow(p.a, Dim);
  return M;
}

template <int Dim>
std::vector<Vec<Dim>> interior_points(std::mt19937_64& rng, int n, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<Vec<Dim>> q(static_cast<size_t>(n));
  for (auto& p : q)
    for (int k = 0; k < Dim; ++k) p[k] = u(rng);
  return q;
}

// Largest |∂b − FD(b)| relative to the scale of ∂b at xq (central differences, step h·a).
template <int Dim>
double fd_error(const CorrectionParams& p, const ParticleSet<Dim>& s, const Vec<Dim>& xq) {
  BasisVec<Dim> b;
  BasisJac<Dim> db;
  correct<Dim>(p, s, xq, b, db);
  const double h = 1e-5 * p.a;
  double err = 0.0;
  for (int k = 0; k < Dim; ++k) {
    Vec<Dim> xp = xq, xm = xq;
    xp[k] += h;
    xm[k] -= h;
    BasisVec<Dim> bp, bm;
    BasisJac<Dim> dummy;
    correct<Dim>(p, s, xp, bp, dummy);
    correct<Dim>(p, s, xm, bm, dummy);
    err = std::max(err, ((bp - bm) / (2.0 * h) - db.col(k)).cwiseAbs().maxCoeff());
  }
  return err / std::max(db.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff() / p.a);
}

template <int Dim>
void test_healthy(double a_ratio, double eps) {
  ScopedContext ctx(format("jittered lattice dim=%d a/dx=%.2f eps=%g", Dim, a_ratio, eps));
  const int m = Dim == 2 ? 12 : 8;
  const double dx = 0.1;
  const auto s = jittered_lattice<Dim>(m, dx, 0.3, 7 + Dim);
  CorrectionParams p;
  p.a = a_ratio * dx;
  p.regularization = eps;
  std::mt19937_64 rng(3);
  // Evaluation points at least 2a from the cloud's boundary: full neighborhoods.
  auto points = interior_points<Dim>(rng, 40, 2.5 * p.a, dx * (m - 1) - 2.5 * p.a);
  for (int i = 0; i < 5; ++i) points.push_back(s.x[(s.x.size() / 2) + i]);  // at particles
  double worst_solve = 0, worst_fd = 0, worst_c0 = 0, worst_c1 = 0, worst_l0 = 0, worst_l1 = 0;
  for (const auto& xq : points) {
    BasisVec<Dim> b;
    BasisJac<Dim> db;
    const bool guarded = correct<Dim>(p, s, xq, b, db);
    CHECK(!guarded);
    // M b = e0 (round-off relative to ‖M‖‖b‖).
    const MomentMat<Dim> M = moment_matrix<Dim>(p, s, xq);
    BasisVec<Dim> e0 = BasisVec<Dim>::Zero();
    e0[0] = 1.0;
    worst_solve = std::max(worst_solve, (M * b - e0).cwiseAbs().maxCoeff() /
                                            (M.cwiseAbs().maxCoeff() * b.cwiseAbs().maxCoeff()));
    worst_fd = std::max(worst_fd, fd_error<Dim>(p, s, xq));

    // Consistency identities from shape_pair: Σ N = 1, Σ ∇N = 0 (any ε);
    // Σ N (x_i − x) = 0, Σ ∇N ⊗ (x_i − x) = I (ε = 0).
    double sum_n = 0.0;
    Vec<Dim> sum_grad = Vec<Dim>::Zero(), sum_nx = Vec<Dim>::Zero();
    Mat<Dim> sum_gx = Mat<Dim>::Zero();
    double grad_scale = 0.0;
    for (size_t i = 0; i < s.x.size(); ++i) {
      const Vec<Dim> r = (s.x[i] - xq) / p.a;
      Vec<Dim> g;
      const double n = shape_pair<Dim>(b, db, r, s.V[i], 1.0 / p.a, g);
      CHECK(n == shape_value<Dim>(b, r, s.V[i]));
      sum_n += n;
      sum_grad += g;
      sum_nx += n * (s.x[i] - xq);
      sum_gx += g * (s.x[i] - xq).transpose();  // (∇N ⊗ x)_{kl} = ∂_k N x_l
      grad_scale = std::max(grad_scale, g.cwiseAbs().maxCoeff());
    }
    worst_c0 = std::max(worst_c0, std::abs(sum_n - 1.0));
    worst_c1 = std::max(worst_c1, sum_grad.cwiseAbs().maxCoeff() * p.a);
    if (eps == 0.0) {
      worst_l0 = std::max(worst_l0, sum_nx.cwiseAbs().maxCoeff() / p.a);
      worst_l1 = std::max(worst_l1, (sum_gx - Mat<Dim>::Identity()).cwiseAbs().maxCoeff());
    }
  }
  CHECK(worst_solve < 1e-13);
  CHECK_NEAR(worst_fd, 0.0, 1e-7);
  CHECK_NEAR(worst_c0, 0.0, 1e-13);
  CHECK_NEAR(worst_c1, 0.0, 1e-12);
  CHECK_NEAR(worst_l0, 0.0, 1e-13);
  CHECK_NEAR(worst_l1, 0.0, 1e-12);
}

// Degenerate neighborhoods where the conditioning guard acts: ∂b must still be the
// derivative of b (the guard term depends on x), and Σ N = 1, Σ ∇N = 0 still hold.
template <int Dim>
void test_guarded(double eps) {
  ScopedContext ctx(format("guarded dim=%d eps=%g", Dim, eps));
  // A line of particles along (1, 0.5, 0.25) and copies offset by 0.02 a across it (one in
  // 2D, two in 3D): thin, so λ_min of the offset covariance is ~1e-4 a² and the guard ramps
  // in smoothly (0 < t < 1), which exercises the derivative of the ramp.
  ParticleSet<Dim> line, thin;
  Vec<Dim> dir, across;
  dir[0] = 1.0;
  dir[1] = 0.5;
  if (Dim == 3) dir[2] = 0.25;
  for (int i = 0; i < 12; ++i) {
    line.x.push_back(0.9 * i * dir);
    line.V.push_back(1.0);
  }
  thin = line;
  for (int c = 1; c < Dim; ++c) {
    across.setZero();
    across[c] = 0.02;
    for (int i = 0; i < 12; ++i) {
      thin.x.push_back(0.9 * i * dir + across);
      thin.V.push_back(1.0);
    }
  }
  CorrectionParams p;
  p.a = 1.0;
  p.regularization = eps;
  for (const auto* s : {&line, &thin}) {
    ScopedContext c(s == &line ? "collinear" : "thin (2 rows in 2D, 3 in 3D)");
    int guarded_count = 0;
    for (int i = 3; i < 8; ++i) {
      Vec<Dim> xq = 0.9 * (i + 0.37) * dir;
      xq[1] += 0.013;  // slightly off the line
      BasisVec<Dim> b;
      BasisJac<Dim> db;
      const bool guarded = correct<Dim>(p, *s, xq, b, db);
      guarded_count += guarded ? 1 : 0;
      CHECK(b.allFinite() && db.allFinite());
      const double fd = fd_error<Dim>(p, *s, xq);
      CHECK_MSG(fd < 1e-6, format("point %d: relative FD error of db %.3e", i, fd));
      double sum_n = 0.0;
      Vec<Dim> sum_grad = Vec<Dim>::Zero();
      double scale = 0.0;  // size of the terms that cancel in Σ ∇N
      for (size_t j = 0; j < s->x.size(); ++j) {
        Vec<Dim> g;
        const Vec<Dim> r = (s->x[j] - xq) / p.a;
        sum_n += shape_pair<Dim>(b, db, r, s->V[j], 1.0 / p.a, g);
        sum_grad += g;
        scale = std::max(scale, g.cwiseAbs().maxCoeff());
      }
      CHECK_NEAR(sum_n, 1.0, 1e-11);
      CHECK(sum_grad.cwiseAbs().maxCoeff() <= 1e-11 * std::max(1.0, scale));
    }
    // With ε = 0 every point of these sets is guarded (ε = 1e-3 alone may suffice).
    if (eps == 0.0) CHECK(guarded_count == 5);
  }
}

// No particle inside the support: b = 0, ∂b = 0, not reported as guarded.
template <int Dim>
void test_empty() {
  ScopedContext ctx(format("empty neighborhood dim=%d", Dim));
  ParticleSet<Dim> s;
  s.x.push_back(Vec<Dim>::Constant(10.0));
  s.V.push_back(1.0);
  CorrectionParams p;
  BasisVec<Dim> b;
  BasisJac<Dim> db;
  CHECK(!correct<Dim>(p, s, Vec<Dim>::Zero(), b, db));
  CHECK(b.isZero(0.0) && db.isZero(0.0));
}

// compute_correction (grid + lists, periodic box) gives the same b, ∂b as correct_at.
template <int Dim>
void test_cache_matches_pointwise() {
  ScopedContext ctx(format("compute_correction vs correct_at dim=%d", Dim));
  const int m = Dim == 2 ? 10 : 7;
  const auto s = jittered_lattice<Dim>(m, 1.0, 0.25, 11);
  CorrectionParams p;
  p.a = 1.0;
  p.regularization = 0.0;
  PeriodicBox<Dim> box;  // unit-spacing lattice in [−0.5, m − 0.5) is periodic with period m
  box.lo = Vec<Dim>::Constant(-0.5);
  box.hi = Vec<Dim>::Constant(m - 0.5);
  for (int k = 0; k < Dim; ++k) box.periodic[k] = true;
  NeighborGrid<Dim> grid;
  grid.build(s.x.data(), static_cast<Index>(s.x.size()), 2.0 * p.a, box);
  NeighborList list;
  build_neighbor_list(grid, s.x.data(), static_cast<Index>(s.x.size()), 2.0 * p.a, list);
  CorrectionCache<Dim> cache;
  compute_correction<Dim>(p, box, s.x.data(), static_cast<Index>(s.x.size()), s.x.data(),
                          s.V.data(), list, cache);
  double worst = 0.0, worst_lin = 0.0;
  for (size_t q = 0; q < s.x.size(); ++q) {
    // Pointwise with minimum-image offsets over all particles.
    auto for_each = [&](auto&& g) {
      for (size_t i = 0; i < s.x.size(); ++i)
        g(Vec<Dim>(box.displacement(s.x[q], s.x[i]) / p.a), s.V[i]);
    };
    BasisVec<Dim> b;
    BasisJac<Dim> db;
    correct_at<Dim>(p, for_each, b, db);
    // Same neighbors, possibly another summation order: agree to round-off.
    worst = std::max(worst, (b - cache.b[q]).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff());
    worst = std::max(worst, (db - cache.db[q]).cwiseAbs().maxCoeff() / db.cwiseAbs().maxCoeff());
    Mat<Dim> G = Mat<Dim>::Zero();
    for (Index k = list.offsets[q]; k < list.offsets[q + 1]; ++k) {
      const Vec<Dim> d = box.displacement(s.x[q], s.x[list.indices[k]]);
      Vec<Dim> g;
      shape_pair<Dim>(cache.b[q], cache.db[q], d / p.a, s.V[list.indices[k]], 1.0 / p.a, g);
      G += g * d.transpose();
    }
    worst_lin = std::max(worst_lin, (G - Mat<Dim>::Identity()).cwiseAbs().maxCoeff());
  }
  CHECK_NEAR(worst, 0.0, 1e-12);
  CHECK_NEAR(worst_lin, 0.0, 1e-12);  // Σ ∇N ⊗ d = I across the periodic faces too
}

}  // namespace

int main() {
  for (double eps : {0.0, 1e-3, 1e-1}) {
    for (double ar : {1.0, 1.5}) {
      test_healthy<2>(ar, eps);
      test_healthy<3>(ar, eps);
    }
  }
  for (double eps : {0.0, 1e-3}) {
    test_guarded<2>(eps);
    test_guarded<3>(eps);
  }
  test_empty<2>();
  test_empty<3>();
  test_cache_matches_pointwise<2>();
  test_cache_matches_pointwise<3>();
  return mlsrk::test::report("test_correction");
}
