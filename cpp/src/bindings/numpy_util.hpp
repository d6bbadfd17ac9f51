#pragma once
// Conversions between NumPy arrays and the core's contiguous storage. Inputs are checked
// here so that errors name the argument and the expected shape.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "mlsrk/core/types.hpp"

namespace mlsrk::bind {

namespace py = pybind11;
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

inline std::string shape_string(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// (n, Dim) float array → vector of points (copied: NumPy memory may be unaligned).
template <int Dim>
std::vector<Vec<Dim>> points_from(const DoubleArray& a, const char* name) {
  if (a.ndim() != 2 || a.shape(1) != Dim)
    throw py::value_error(std::string(name) + " must have shape (n, " + std::to_string(Dim) +
                          "), got " + shape_string(a));
  std::vector<Vec<Dim>> out(static_cast<size_t>(a.shape(0)));
  auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (int k = 0; k < Dim; ++k) out[i][k] = r(i, k);
  return out;
}

// Moves a vector into a NumPy array that owns it (no copy). `shape` is the array shape;
// the vector's scalar count must match its product.
template <class Scalar, class T>
py::array_t<Scalar> to_numpy(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
  auto* owner = new std::vector<T>(std::move(v));
  py::capsule free_when_done(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<Scalar>(shape, reinterpret_cast<Scalar*>(owner->data()), free_when_done);
}

// A Dim-vector from a list, naming the argument if its length is wrong.
template <int Dim>
Vec<Dim> vec_from(const std::vector<double>& v, const char* name) {
  if (v.size() != Dim)
    throw py::value_error(std::string(name) + " must have " + std::to_string(Dim) + " entries");
  Vec<Dim> out;
  for (int k = 0; k < Dim; ++k) out[k] = v[k];
  return out;
}

}  // namespace mlsrk::bind
