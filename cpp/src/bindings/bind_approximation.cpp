// Bindings of the approximation module: neighbor lists, correction, shape functions,
// and the timing of the two core passes (benchmarks/core_throughput.py). Argument values are validated in python/mlsrk; shapes are checked here.
#include <pybind11/stl.h>

#include <chrono>

#include "mlsrk/approximation/correction.hpp"
#include "mlsrk/approximation/neighbor_grid.hpp"
#include "mlsrk/approximation/shape_functions.hpp"
#include "numpy_util.hpp"

namespace mlsrk::bind {

namespace {

template <int Dim>
PeriodicBox<Dim> box_from(const std::vector<double>& lo, const std::vector<double>& hi,
                          const std::vector<bool>& periodic) {
  PeriodicBox<Dim> box;
  if (periodic.empty()) return box;
  if (lo.size() != Dim || hi.size() != Dim || periodic.size() != Dim)
    throw py::value_error("box_lo, box_hi and periodic must each have " + std::to_string(Dim) +
                          " entries");
  for (int k = 0; k < Dim; ++k) {
    box.lo[k] = lo[k];
    box.hi[k] = hi[k];
    box.periodic[k] = periodic[k];
  }
  return box;
}

std::vector<double> volumes_from(const DoubleArray& v, py::ssize_t n) {
  if (v.ndim() != 1 || v.shape(0) != n)
    throw py::value_error("volumes must have shape (" + std::to_string(n) + ",), got " +
                          shape_string(v));
  return std::vector<double>(v.data(), v.data() + n);
}

template <int Dim>
py::dict shape_functions(const DoubleArray& points, const DoubleArray& positions,
                         const DoubleArray& volumes, double a, double regularization, double guard,
                         const std::vector<double>& lo, const std::vector<double>& hi,
                         const std::vector<bool>& periodic) {
  const auto q = points_from<Dim>(points, "points");
  const auto x = points_from<Dim>(positions, "positions");
  const auto V = volumes_from(volumes, positions.shape(0));
  const auto box = box_from<Dim>(lo, hi, periodic);
  ShapeFunctionTable<Dim> t;
  {
    py::gil_scoped_release release;
    evaluate_shape_functions<Dim>({a, regularization, guard}, box, q.data(),
                                  static_cast<Index>(q.size()), x.data(), V.data(),
                                  static_cast<Index>(x.size()), t);
  }
  const auto nnz = static_cast<py::ssize_t>(t.values.size());
  py::dict out;
  out["offsets"] = to_numpy<Index>(std::move(t.rows.offsets), {static_cast<py::ssize_t>(q.size()) + 1});
  out["indices"] = to_numpy<std::int32_t>(std::move(t.rows.indices), {nnz});
  out["values"] = to_numpy<double>(std::move(t.values), {nnz});
  out["gradients"] = to_numpy<double>(std::move(t.gradients), {nnz, Dim});
  out["guarded"] = to_numpy<std::uint8_t>(std::move(t.guarded), {static_cast<py::ssize_t>(q.size())});
  return out;
}

template <int Dim>
py::tuple neighbor_list(const DoubleArray& points, double radius, const std::vector<double>& lo,
                        const std::vector<double>& hi, const std::vector<bool>& periodic) {
  const auto x = points_from<Dim>(points, "points");
  const auto box = box_from<Dim>(lo, hi, periodic);
  NeighborList list;
  {
    py::gil_scoped_release release;
    NeighborGrid<Dim> grid;
    grid.build(x.data(), static_cast<Index>(x.size()), radius, box);
    build_neighbor_list(grid, x.data(), static_cast<Index>(x.size()), radius, list);
  }
  const auto n = static_cast<py::ssize_t>(x.size());
  const auto nnz = static_cast<py::ssize_t>(list.indices.size());
  return py::make_tuple(to_numpy<Index>(std::move(list.offsets), {n + 1}),
                        to_numpy<std::int32_t>(std::move(list.indices), {nnz}));
}

// Wall time of the two core passes on a particle set (for benchmarks/core_throughput.py):
// neighbor grid + lists, then b and ∂b for every particle. Repeated `repeats` times; the
// best time of each pass is returned.
template <int Dim>
py::dict time_core_passes(const DoubleArray& positions, const DoubleArray& volumes, double a,
                          double regularization, int repeats) {
  const auto x = points_from<Dim>(positions, "positions");
  const auto V = volumes_from(volumes, positions.shape(0));
  const auto n = static_cast<Index>(x.size());
  const double support = kKernelSupport * a;
  double best_grid = 1e300, best_list = 1e300, best_corr = 1e300;
  Index nnz = 0;
  {
    py::gil_scoped_release release;
    using clock = std::chrono::steady_clock;
    NeighborGrid<Dim> grid;
    NeighborList list;
    CorrectionCache<Dim> cache;
    PeriodicBox<Dim> box;
    for (int rep = 0; rep < repeats; ++rep) {
      const auto t0 = clock::now();
      grid.build(x.data(), n, 0.5 * support, box);
      const auto t1 = clock::now();
      build_neighbor_list(grid, x.data(), n, support, list);
      const auto t2 = clock::now();
      compute_correction<Dim>({a, regularization, 1e-3}, box, x.data(), n, x.data(), V.data(),
                              list, cache);
      const auto t3 = clock::now();
      best_grid = std::min(best_grid, std::chrono::duration<double>(t1 - t0).count());
      best_list = std::min(best_list, std::chrono::duration<double>(t2 - t1).count());
      best_corr = std::min(best_corr, std::chrono::duration<double>(t3 - t2).count());
      nnz = list.nnz();
    }
  }
  py::dict out;
  out["grid_seconds"] = best_grid;
  out["list_seconds"] = best_list;
  out["correction_seconds"] = best_corr;
  out["nnz"] = nnz;
  return out;
}

template <int Dim>
void bind_dim(py::module_& m) {
  const std::string s = "_" + std::to_string(Dim) + "d";
  m.def(("shape_functions" + s).c_str(), &shape_functions<Dim>, py::arg("points"),
        py::arg("positions"), py::arg("volumes"), py::arg("a"), py::arg("regularization"),
        py::arg("guard"), py::arg("box_lo"), py::arg("box_hi"), py::arg("periodic"));
  m.def(("neighbor_list" + s).c_str(), &neighbor_list<Dim>, py::arg("points"), py::arg("radius"),
        py::arg("box_lo"), py::arg("box_hi"), py::arg("periodic"));
  m.def(("time_core_passes" + s).c_str(), &time_core_passes<Dim>, py::arg("positions"),
        py::arg("volumes"), py::arg("a"), py::arg("regularization"), py::arg("repeats"));
}

}  // namespace

void bind_approximation(py::module_& m) {
  bind_dim<2>(m);
  bind_dim<3>(m);
}

}  // namespace mlsrk::bind
