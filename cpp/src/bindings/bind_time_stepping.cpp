// Bindings of the time_stepping module: mlsrk._core.Solver2d / Solver3d, SolverParams,
// DivergenceError and the particle field table. Particle fields are
// NumPy views into the solver's storage that keep the solver alive; they stay valid
// until particles are added (storage may move then).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/numpy.h>

#include <optional>
#include <type_traits>

#include "mlsrk/materials/energy.hpp"
#include "mlsrk/materials/hydrostatic.hpp"
#include "mlsrk/materials/material_models.hpp"
#include "mlsrk/time_stepping/solver.hpp"
#include "numpy_util.hpp"

namespace mlsrk::bind {

namespace {

template <class T, int Rows, int Cols>
py::array view_of(std::vector<Eigen::Matrix<double, Rows, Cols>>& v, py::handle owner) {
  const auto n = static_cast<py::ssize_t>(v.size());
  constexpr py::ssize_t d = sizeof(double);
  double* data = v.empty() ? nullptr : v.data()->data();
  if constexpr (Cols == 1) {
    return py::array_t<double>({n, static_cast<py::ssize_t>(Rows)},
                               {static_cast<py::ssize_t>(sizeof(v[0])), d}, data, owner);
  } else {
    // column-major block per particle: (r, c) at r + Rows·c
    return py::array_t<double>({n, static_cast<py::ssize_t>(Rows), static_cast<py::ssize_t>(Cols)},
                               {static_cast<py::ssize_t>(sizeof(v[0])), d, Rows * d}, data, owner);
  }
}

template <class T>
py::array scalar_view(std::vector<T>& v, py::handle owner) {
  return py::array_t<T>({static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(T))},
                        v.data(), owner);
}

template <int Rows, int Cols>
py::array view(std::vector<Eigen::Matrix<double, Rows, Cols>>& v, py::handle owner) {
  return view_of<double>(v, owner);
}
template <class T>
std::enable_if_t<std::is_arithmetic_v<T>, py::array> view(std::vector<T>& v, py::handle owner) {
  return scalar_view(v, owner);
}

// One read-only view property per state field of for_each_field (particles.hpp).
template <int Dim>
void bind_state_views(py::class_<Solver<Dim>>& cls) {
  ParticleData<Dim> none;
  int count = 0;
  for_each_field(none, [&](const ParticleFieldInfo& info, auto&) {
    const int index = count++;
    cls.def_property_readonly(info.name, [index](py::object self) {
      py::array out;
      int k = 0;
      for_each_field(self.cast<Solver<Dim>&>().particles(), [&](const ParticleFieldInfo&, auto& v) {
        if (k++ == index) out = view(v, self);
      });
      return out;
    }, info.doc);
  });
}

const char* shape_name(FieldShape s) {
  static const char* names[] = {"scalar", "vector", "matrix", "phases"};
  return names[static_cast<int>(s)];
}

py::dict field_dict(const ParticleFieldInfo& info, py::dtype dtype) {
  static const char* when[] = {"always", "plastic", "mixture"};
  py::dict d;
  d["name"] = info.name;
  d["frame_name"] = info.frame_name;
  d["shape"] = shape_name(info.shape);
  d["dtype"] = dtype;
  d["unit"] = info.unit;
  d["doc"] = info.doc;
  d["checkpoint"] = info.checkpoint;
  d["when"] = when[static_cast<int>(info.when)];
  d["positive"] = info.positive;
  return d;
}

// The per-particle field table for Python (mlsrk.fields): state fields, then derived ones.
py::list particle_fields() {
  py::list out;
  ParticleData<2> none;
  for_each_field(none, [&](const ParticleFieldInfo& info, auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    if constexpr (std::is_arithmetic_v<T>)
      out.append(field_dict(info, py::dtype::of<T>()));
    else
      out.append(field_dict(info, py::dtype::of<double>()));
  });
  for (const auto& info : derived_field_table()) out.append(field_dict(info, py::dtype::of<double>()));
  return out;
}

template <int Dim>
void bind_solver_dim(py::module_& m, const char* name) {
  using S = Solver<Dim>;
  py::class_<S> cls(m, name);
  cls
      .def(py::init([](const SolverParams& params, const std::vector<double>& lo,
                       const std::vector<double>& hi, const std::vector<bool>& periodic,
                       const std::vector<double>& gravity) {
             PeriodicBox<Dim> box;
             box.lo = vec_from<Dim>(lo, "domain lo");
             box.hi = vec_from<Dim>(hi, "domain hi");
             if (periodic.size() != Dim) throw py::value_error("periodic must have Dim entries");
             for (int k = 0; k < Dim; ++k) box.periodic[k] = periodic[k];
             return new S(params, box, vec_from<Dim>(gravity, "gravity"));
           }),
           py::arg("params"), py::arg("lo"), py::arg("hi"), py::arg("periodic"), py::arg("gravity"))
      .def("add_material", &S::add_material, py::arg("material"))
      .def("add_particles",
           [](S& s, const DoubleArray& x, const DoubleArray& V, const DoubleArray& u, int mat,
              bool kinematic, std::optional<DoubleArray> c, bool lagrangian) {
             auto xs = points_from<Dim>(x, "positions");
             auto us = points_from<Dim>(u, "velocities");
             if (V.ndim() != 1 || V.shape(0) != static_cast<py::ssize_t>(xs.size()))
               throw py::value_error("volumes must have shape (n,)");
             std::vector<double> Vs(V.data(), V.data() + V.shape(0));
             std::vector<Concentration> cs;
             if (c) {
               if (c->ndim() != 2 || c->shape(0) != static_cast<py::ssize_t>(xs.size()) ||
                   c->shape(1) != kMaxPhases)
                 throw py::value_error("concentrations must have shape (n, " +
                                       std::to_string(kMaxPhases) + "), got " + shape_string(*c));
               auto r = c->unchecked<2>();
               cs.resize(xs.size());
               for (size_t i = 0; i < xs.size(); ++i)
                 for (int k = 0; k < kMaxPhases; ++k) cs[i][k] = r(i, k);
             }
             s.add_particles(xs, Vs, us, mat, kinematic, cs, lagrangian);
           },
           py::arg("positions"), py::arg("volumes"), py::arg("velocities"), py::arg("material"),
           py::arg("kinematic") = false, py::arg("concentrations") = py::none(),
           py::arg("lagrangian") = false)
      .def("add_collider", &S::add_collider, py::arg("collider"))
      .def("set_phase_field", &S::set_phase_field, py::arg("params"))
      .def_property_readonly("phase_field_params", &S::phase_field_params)
      .def("phase_field_energy", [](S& s) {
             py::gil_scoped_release release;
             return s.phase_field_energy();
           })
      .def("phase_field_total", [](S& s) {
             Concentration t;
             {
               py::gil_scoped_release release;
               t = s.phase_field_total();
             }
             return std::vector<double>(t.data(), t.data() + kMaxPhases);
           })
      .def("phase_field_dt", [](S& s) {
             py::gil_scoped_release release;
             return s.phase_field_dt();
           })
      .def_property("phase_field_laplacian_radius",
                    [](S& s) { return s.phase_field().laplacian_radius(); },
                    [](S& s, double v) { s.phase_field().set_laplacian_radius(v); })
      .def_property_readonly("phase_field_evaluations", [](S& s) { return s.phase_field().last_evaluations(); })
      .def_property_readonly("phase_field_clipped", [](S& s) { return s.phase_field().clipped_amount(); })
      .def_property_readonly("phase_field_clipped_count", [](S& s) { return s.phase_field().clipped_count(); })
      .def("set_walls", &S::set_walls, py::arg("enabled"), py::arg("contact"), py::arg("friction"))
      .def("set_partition", [](S& s, Index owned, py::object sum, py::object max, py::object components,
                               py::object refresh) {
             // Python callables behind the core's Partition (partition.hpp): they get NumPy
             // views of the core's buffers and change them in place, under the GIL (the
             // step runs without it).
             Partition p;
             p.owned = owned;
             if (owned >= 0) {
               p.sum = [sum](std::vector<double>& v) {
                 py::gil_scoped_acquire gil;
                 sum(py::array_t<double>({static_cast<py::ssize_t>(v.size())}, {sizeof(double)}, v.data(), py::none()));
               };
               p.max = [max](std::vector<double>& v) {
                 py::gil_scoped_acquire gil;
                 max(py::array_t<double>({static_cast<py::ssize_t>(v.size())}, {sizeof(double)}, v.data(), py::none()));
               };
               p.components = [components](std::vector<Index>& label, Index count) {
                 py::gil_scoped_acquire gil;
                 py::object r = components(
                     py::array_t<Index>({static_cast<py::ssize_t>(label.size())}, {sizeof(Index)}, label.data(), py::none()),
                     count);
                 return r.cast<Index>();
               };
               if (!refresh.is_none())
                 p.refresh = [refresh](double* v, Index rows, int width) {
                   py::gil_scoped_acquire gil;
                   const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(rows), width},
                       strides{static_cast<py::ssize_t>(width * sizeof(double)), sizeof(double)};
                   refresh(py::array_t<double>(shape, strides, v, py::none()));
                 };
             }
             s.set_partition(std::move(p));
           }, py::arg("owned"), py::arg("sum"), py::arg("max"), py::arg("components"),
           py::arg("refresh") = py::none(),
           "Makes this solver one piece of a distributed run (partition.hpp): rows [0, owned) "
           "are its own; sum(a) / max(a) reduce a float64 array in place over the pieces, "
           "components(labels, count) makes the component labels global in place and returns "
           "their count, refresh(a) overwrites the halo rows of a (rows, width) float64 array "
           "in place with their owners' values (the implicit solve's iterates; None: no "
           "implicit steps in this piece). owned < 0: the single-process solver again.")
      .def_property_readonly("partition_owned", [](const S& s) { return s.partition().owned; })
      .def("resize_particles", &S::resize_particles, py::arg("n"),
           "Sets the particle count (new rows zeroed); the views must be fetched again.")
      .def("select_particles", [](S& s, py::array_t<Index, py::array::c_style | py::array::forcecast> rows) {
             if (rows.ndim() != 1) throw py::value_error("rows must have shape (k,)");
             std::vector<Index> r(rows.data(), rows.data() + rows.shape(0));
             s.select_particles(r);
           }, py::arg("rows"),
           "Keeps the particles of storage rows `rows` in that order, drops the rest; the views "
           "must be fetched again.")
      .def("check_time_step", &S::check_time_step, py::arg("dt"),
           "The runaway check of an adaptive step for a step size chosen elsewhere.")
      .def("stable_dt", &S::stable_dt)
      .def("step", [](S& s, double dt, double bound) {
             py::gil_scoped_release release;
             return bound > 0.0 ? s.step(dt, bound) : s.step(dt);
           }, py::arg("dt") = 0.0, py::arg("bound") = 0.0,
           "One step of dt (0: the stable Δt); bound > 0: the stable Δt it was shortened "
           "from (as advance() does to land on a time).")
      .def("advance", [](S& s, double until) {
             py::gil_scoped_release release;
             return s.advance(until);
           }, py::arg("until"))
      .def("compute_forces", [](S& s) {
             py::gil_scoped_release release;
             s.compute_forces();
           })
      .def("linearized_force", [](S& s, py::array_t<double, py::array::c_style | py::array::forcecast> u,
                                  double dt) {
             if (u.ndim() != 2 || u.shape(1) != Dim || u.shape(0) != static_cast<py::ssize_t>(s.particles().size()))
               throw std::invalid_argument("linearized_force: u must have shape (particles, dim)");
             std::vector<Vec<Dim>> vel(static_cast<size_t>(u.shape(0)));
             for (py::ssize_t i = 0; i < u.shape(0); ++i)
               for (int k = 0; k < Dim; ++k) vel[i][k] = u.at(i, k);
             std::vector<Vec<Dim>> f = s.linearized_force(vel, dt);
             py::array_t<double> out({u.shape(0), static_cast<py::ssize_t>(Dim)});
             for (py::ssize_t i = 0; i < u.shape(0); ++i)
               for (int k = 0; k < Dim; ++k) out.mutable_at(i, k) = f[i][k];
             return out;
           }, py::arg("u"), py::arg("dt"),
           "The implicit step's force increment F(u) over a step dt (implicit_step.hpp).")
      .def_property_readonly("size", [](const S& s) { return s.particles().size(); })
      .def_property_readonly("time", &S::time)
      .def("set_time", &S::set_time)
      .def_property_readonly("steps", &S::steps)
      .def("set_steps", &S::set_steps, py::arg("steps"))
      .def_property_readonly("last_dt", &S::last_dt)
      .def_property("step_bound", &S::step_bound, &S::set_step_bound)
      .def_property_readonly("nnz", [](const S& s) { return s.neighbors().nnz(); })
      .def_property_readonly("ghost_count", &S::ghost_count)
      .def_property_readonly("neighbor_builds", &S::neighbor_builds,
                             "neighbor lists built from the grid so far (neighbor_skin.hpp)")
      .def_property_readonly("neighbor_reuses", &S::neighbor_reuses,
                             "neighbor lists filtered from the skin's candidates so far")
      .def_property_readonly("has_plastic", &S::has_plastic)
      .def_property_readonly("has_mixture", &S::has_mixture)
      .def_property_readonly("timings", [](const S& s) {
             py::dict d;
             for (int p = 0; p < kPassCount; ++p) d[pass_name(p)] = s.timings()[p];
             return d;
           })
      .def("reset_timings", &S::reset_timings)
      .def_property_readonly("implicit_stats", [](const S& s) {
             const ImplicitStats& st = s.implicit_stats();
             py::dict d;
             d["iterations"] = st.iterations;
             d["residual"] = st.residual;
             d["total_iterations"] = st.total_iterations;
             d["solves"] = st.solves;
             d["max_residual"] = st.max_residual;
             return d;
           })
      .def("collider", [](S& s, int k) { return s.colliders().at(k); })
      .def("set_collider", [](S& s, int k, const Collider<Dim>& c) { s.colliders().at(k) = c; })
      .def_property_readonly("force", [](py::object self) { return view_of<double>(self.cast<S&>().force(), self); })
      .def_property_readonly("lumped_mass", [](py::object self) { return scalar_view(self.cast<S&>().lumped_mass(), self); })
      .def_property_readonly("pressure", [](py::object self) { return scalar_view(self.cast<S&>().pressure(), self); })
      .def("elastic_energy", [](const S& s) { return elastic_energy<Dim>(s.particles(), s.materials()); },
           "Σ V0 ψ(F_e) with each particle's (mixed) parameters (energy.hpp).")
      .def("set_hydrostatic", [](S& s, const std::vector<Index>& rows, int material,
                                 const std::vector<double>& gravity, double surface_pressure) {
             const MaterialParams& m = s.materials().at(material);
             if (!m.fluid() || m.phases != 0)
               throw py::value_error("set_hydrostatic: material " + std::to_string(material) +
                                     " is not a fluid");
             for (Index r : rows)
               if (r < 0 || r >= s.particles().size()) throw py::value_error("set_hydrostatic: row out of range");
             const double h = s.params().spacing;
             if (s.params().number_density) {
               double C, kappa;
               number_density_constants<Dim>(h, s.params().kernel_scale * h, C, kappa);
               compress_hydrostatic<Dim>(s.particles(), rows, m, vec_from<Dim>(gravity, "gravity"), h, kappa,
                                         surface_pressure);
             } else {
               set_hydrostatic<Dim>(s.particles(), rows, m, vec_from<Dim>(gravity, "gravity"), h, surface_pressure);
             }
           }, py::arg("rows"), py::arg("material"), py::arg("gravity"), py::arg("surface_pressure") = 0.0,
           "Hydrostatic start of the fluid particles `rows` (storage rows) of `material` under "
           "`surface_pressure` at their top (hydrostatic.hpp).");
  bind_state_views<Dim>(cls);

}

// SolverParams with one property per row of solver_param_table (a choice as its name),
// check_solver_params, and solver_parameters(): the table for Python (mlsrk.parameters).
void bind_solver_params(py::module_& m) {
  auto cls = py::class_<SolverParams>(m, "SolverParams").def(py::init<>());
  for (const SolverParamInfo& info : solver_param_table()) {
    const SolverParamInfo* row = &info;
    py::cpp_function getter([row](const SolverParams& p) -> py::object {
      const double v = row->get(p);
      if (row->is_choice()) return py::str(row->choices[v != 0.0]);
      if (row->is_bool()) return py::bool_(v != 0.0);
      if (row->is_int()) return py::int_(static_cast<long long>(v));
      return py::float_(v);
    });
    py::cpp_function setter([row](SolverParams& p, py::object v) {
      if (row->is_choice()) {
        const std::string s = v.cast<std::string>();
        if (s != row->choices[0] && s != row->choices[1])
          throw py::value_error(std::string(row->name) + " must be " + range_text(*row) +
                                ", got \"" + s + "\"");
        row->set(p, s == row->choices[1]);
      } else if (row->is_bool()) {
        row->set(p, v.cast<bool>());
      } else if (row->is_int()) {
        row->set(p, static_cast<double>(v.cast<long long>()));
      } else {
        row->set(p, v.cast<double>());
      }
    });
    cls.def_property(info.name, getter, setter, info.doc);
  }
  m.def("check_solver_params", &check_solver_params, py::arg("params"),
        "Raises ValueError naming the first parameter out of its range.");
  m.def("solver_param_in_range", [](const std::string& name, double v) {
    const SolverParamInfo* info = find_solver_param(name);
    if (!info) throw py::value_error("unknown solver parameter " + name);
    return in_range(*info, v);
  }, py::arg("name"), py::arg("value"));
  m.def("solver_parameters", []() {
    py::list out;
    for (const SolverParamInfo& info : solver_param_table()) {
      py::dict d;
      d["name"] = info.name;
      d["kind"] = info.kind();
      d["default"] = py::getattr(py::cast(SolverParams{}), info.name);
      d["lo"] = info.lo;
      d["hi"] = info.hi;
      d["lo_open"] = info.lo_open;
      d["hi_open"] = info.hi_open;
      d["range"] = range_text(info);
      d["unit"] = info.unit;
      d["doc"] = info.doc;
      d["note"] = info.note;
      d["choices"] = info.choices;
      out.append(d);
    }
    return out;
  }, "The solver parameter table (solver_params.hpp): one dict per parameter.");
}

}  // namespace

void bind_time_stepping(py::module_& m) {
  py::register_exception<DivergenceError>(m, "DivergenceError", PyExc_RuntimeError);

  bind_solver_params(m);
  m.def("particle_fields", &particle_fields,
        "The per-particle field table (particles.hpp, particle_fields.hpp): one dict per field.");

  bind_solver_dim<2>(m, "Solver2d");
  bind_solver_dim<3>(m, "Solver3d");
}

}  // namespace mlsrk::bind
