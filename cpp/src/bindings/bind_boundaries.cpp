// Bindings of the boundaries module: mlsrk._core.Collider2d / Collider3d (collider.hpp)
// and the ColliderShape and Contact enums.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "mlsrk/boundaries/collider.hpp"
#include "numpy_util.hpp"

namespace mlsrk::bind {

namespace {

template <int Dim>
void bind_collider(py::module_& m) {
  py::class_<Collider<Dim>>(m, (std::string("Collider") + std::to_string(Dim) + "d").c_str())
      .def(py::init<>())
      .def_readwrite("shape", &Collider<Dim>::shape)
      .def_readwrite("contact", &Collider<Dim>::contact)
      .def_readwrite("friction", &Collider<Dim>::friction)
      .def_readwrite("inside_out", &Collider<Dim>::inside_out)
      .def_readwrite("center", &Collider<Dim>::center)
      .def_readwrite("normal", &Collider<Dim>::normal)
      .def_readwrite("half", &Collider<Dim>::half)
      .def_readwrite("radius", &Collider<Dim>::radius)
      .def_readwrite("half_height", &Collider<Dim>::half_height)
      .def_readwrite("axis", &Collider<Dim>::axis)
      .def_readwrite("velocity", &Collider<Dim>::velocity)
      .def("distance", [](const Collider<Dim>& c, const std::vector<double>& x) {
        Vec<Dim> n;
        const double phi = c.distance(vec_from<Dim>(x, "x"), n);
        return py::make_tuple(phi, std::vector<double>(n.data(), n.data() + Dim));
      });
}

}  // namespace

void bind_boundaries(py::module_& m) {
  py::enum_<ColliderShape>(m, "ColliderShape")
      .value("Plane", ColliderShape::Plane)
      .value("Box", ColliderShape::Box)
      .value("Sphere", ColliderShape::Sphere)
      .value("Cylinder", ColliderShape::Cylinder);
  py::enum_<Contact>(m, "Contact")
      .value("Sticky", Contact::Sticky)
      .value("Slip", Contact::Slip)
      .value("Separate", Contact::Separate);
  bind_collider<2>(m);
  bind_collider<3>(m);
}

}  // namespace mlsrk::bind
