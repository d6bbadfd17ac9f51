// Bindings of the core module: the threads of the parallel loops (parallel.hpp).
#include <pybind11/pybind11.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "mlsrk/core/parallel.hpp"

namespace mlsrk::bind {

namespace py = pybind11;

void bind_core(py::module_& m) {
  m.def("set_num_threads", [](int n) {
#ifdef _OPENMP
    omp_set_num_threads(n);
#else
    (void)n;
#endif
  }, py::arg("n"), "Threads used by the core's parallel loops.");
  m.def("set_parallel_thresholds", [](Index rows, Index items) {
    if (rows < 0 || items < 0) throw py::value_error("parallel thresholds must be >= 0");
    parallel_min_rows = rows;
    parallel_min_items = items;
  }, py::arg("rows"), py::arg("items"),
  "Work below which a parallel loop runs serially (parallel.hpp): rows of neighbor gathers, "
  "items of O(1) loops. Process-wide; 0, 0 runs every loop in parallel.");
  m.def("get_parallel_thresholds", []() {
    return py::make_tuple(parallel_min_rows.load(), parallel_min_items.load());
  });
  m.def("get_max_threads", []() {
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
  });
  m.attr("has_openmp") =
#ifdef _OPENMP
      true;
#else
      false;
#endif
}

}  // namespace mlsrk::bind
