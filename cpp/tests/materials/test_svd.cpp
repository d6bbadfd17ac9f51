// Signed SVD (svd.hpp): F = U diag(σ) Vᵀ to round-off, U and V rotations, σ sorted with
// only the last one signed (sign det F), all finite, over a corpus of random, nearly
// degenerate, rank-deficient, inverted, zero and badly scaled matrices.
#include <random>

#include "check.hpp"
#include "mlsrk/materials/svd.hpp"

using namespace mlsrk;

template <int Dim>
std::vector<Mat<Dim>> corpus(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Mat<Dim>> out;
  auto random = [&] {
    Mat<Dim> A;
    for (int i = 0; i < Dim * Dim; ++i) A.data()[i] = g(rng);
    return A;
  };
  out.push_back(Mat<Dim>::Zero());
  out.push_back(Mat<Dim>::Identity());
  Mat<Dim> flip = Mat<Dim>::Identity();
  flip(Dim - 1, Dim - 1) = -1.0;
  out.push_back(flip);                       // a reflection: inverted
  out.push_back(-Mat<Dim>::Identity());      // inverted in 2D? det = (−1)^Dim
  for (int k = 0; k < 200; ++k) {
    out.push_back(random());                                    // about half inverted
    out.push_back(Mat<Dim>::Identity() + 1e-9 * random());      // repeated singular values
    Vec<Dim> a = random().col(0), b = random().col(1);
    out.push_back(a * b.transpose());                           // rank 1
    out.push_back(a * b.transpose() + 1e-12 * random());        // nearly rank 1
    out.push_back(1e-150 * random());                           // tiny
    out.push_back(1e150 * random());                            // huge
    Mat<Dim> c = Mat<Dim>::Identity();
    c(0, 0) = 1e-14;                                            // nearly flat
    out.push_back(random() * c);
  }
  return out;
}

template <int Dim>
void run(std::mt19937& rng) {
  mlsrk::test::ScopedContext ctx(mlsrk::test::format("dim=%d", Dim));
  int k = 0;
  for (const Mat<Dim>& F : corpus<Dim>(rng)) {
    mlsrk::test::ScopedContext item(mlsrk::test::format("case %d", k++));
    const Svd<Dim> s = signed_svd(F);
    const double scale = std::max(F.norm(), 1e-300);
    CHECK(s.U.allFinite() && s.V.allFinite() && s.sigma.allFinite());
    CHECK((svd_compose(s) - F).norm() <= 1e-13 * scale);
    CHECK_NEAR(s.U.determinant(), 1.0, 1e-12);
    CHECK_NEAR(s.V.determinant(), 1.0, 1e-12);
    CHECK((s.U.transpose() * s.U - Mat<Dim>::Identity()).norm() < 1e-12);
    CHECK((s.V.transpose() * s.V - Mat<Dim>::Identity()).norm() < 1e-12);
    for (int i = 0; i + 1 < Dim; ++i) CHECK(s.sigma[i] >= std::abs(s.sigma[i + 1]) - 1e-14 * scale);
    for (int i = 0; i + 1 < Dim; ++i) CHECK(s.sigma[i] >= 0.0);
    const double det = F.determinant();
    // The sign is meaningful where det F is not round-off.
    if (std::abs(det) > 1e-10 * std::pow(scale, Dim)) CHECK((s.sigma[Dim - 1] < 0.0) == (det < 0.0));
  }
}

int main() {
  std::mt19937 rng(7);
  run<2>(rng);
  run<3>(rng);
  return mlsrk::test::report("test_svd");
}
