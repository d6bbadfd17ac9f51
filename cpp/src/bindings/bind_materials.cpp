// Bindings of the materials module: the model table and MaterialParams
// (material_models.hpp, material.hpp), and the constitutive building blocks (svd.hpp,
// return_mapping.hpp, mixture.hpp) vectorized over particles, for tests and diagnostics:
// mlsrk._core.signed_svd, return_mapping, yield_function, energy_density,
// fluid_J_at_pressure, mix_params.
#include <pybind11/stl.h>

#include "mlsrk/materials/grain_contact.hpp"
#include "mlsrk/materials/material_models.hpp"
#include "mlsrk/materials/mixture.hpp"
#include "mlsrk/materials/number_density.hpp"
#include "mlsrk/materials/return_mapping.hpp"
#include "mlsrk/materials/svd.hpp"
#include "numpy_util.hpp"

namespace mlsrk::bind {

namespace {

// (n, d, d) C-order array → matrices, checking the shape; d from the array.
template <int Dim>
std::vector<Mat<Dim>> matrices_from(const DoubleArray& a, const char* name) {
  if (a.ndim() != 3 || a.shape(1) != Dim || a.shape(2) != Dim)
    throw py::value_error(std::string(name) + " must have shape (n, " + std::to_string(Dim) + ", " +
                          std::to_string(Dim) + "), got " + shape_string(a));
  std::vector<Mat<Dim>> out(static_cast<size_t>(a.shape(0)));
  auto r = a.unchecked<3>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (int p = 0; p < Dim; ++p)
      for (int q = 0; q < Dim; ++q) out[i](p, q) = r(i, p, q);
  return out;
}

template <int Dim>
py::array_t<double> matrices_to(const std::vector<Mat<Dim>>& v) {
  py::array_t<double> out({static_cast<py::ssize_t>(v.size()), static_cast<py::ssize_t>(Dim),
                           static_cast<py::ssize_t>(Dim)});
  auto w = out.mutable_unchecked<3>();
  for (size_t i = 0; i < v.size(); ++i)
    for (int p = 0; p < Dim; ++p)
      for (int q = 0; q < Dim; ++q) w(i, p, q) = v[i](p, q);
  return out;
}

int dim_of(const DoubleArray& F) {
  if (F.ndim() != 3 || F.shape(1) != F.shape(2) || (F.shape(1) != 2 && F.shape(1) != 3))
    throw py::value_error("F must have shape (n, 2, 2) or (n, 3, 3), got " + shape_string(F));
  return static_cast<int>(F.shape(1));
}

std::vector<double> scalars_from(const DoubleArray& a, py::ssize_t n, const char* name) {
  if (a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error(std::string(name) + " must have shape (" + std::to_string(n) + ",), got " +
                          shape_string(a));
  return std::vector<double>(a.data(), a.data() + n);
}

template <int Dim>
py::tuple svd_dim(const DoubleArray& Fa) {
  auto F = matrices_from<Dim>(Fa, "F");
  std::vector<Mat<Dim>> U(F.size()), V(F.size());
  py::array_t<double> sig({static_cast<py::ssize_t>(F.size()), static_cast<py::ssize_t>(Dim)});
  auto w = sig.mutable_unchecked<2>();
  for (size_t i = 0; i < F.size(); ++i) {
    const Svd<Dim> s = signed_svd(F[i]);
    U[i] = s.U;
    V[i] = s.V;
    for (int k = 0; k < Dim; ++k) w(i, k) = s.sigma[k];
  }
  return py::make_tuple(matrices_to<Dim>(U), sig, matrices_to<Dim>(V));
}

template <int Dim>
py::tuple return_mapping_dim(const MaterialParams& p, const DoubleArray& Fa, const DoubleArray& Ja,
                             double dt) {
  auto F = matrices_from<Dim>(Fa, "F");
  auto Jp = scalars_from(Ja, Fa.shape(0), "Jp");
  for (size_t i = 0; i < F.size(); ++i) return_mapping<Dim>(p, dt, F[i], Jp[i]);
  return py::make_tuple(matrices_to<Dim>(F), py::array_t<double>(Jp.size(), Jp.data()));
}

template <int Dim>
py::array_t<double> yield_dim(const MaterialParams& p, const DoubleArray& Fa) {
  auto F = matrices_from<Dim>(Fa, "F");
  std::vector<double> out(F.size());
  for (size_t i = 0; i < F.size(); ++i) out[i] = yield_function<Dim>(p, F[i]);
  return py::array_t<double>(out.size(), out.data());
}

template <int Dim>
py::array_t<double> energy_dim(const MaterialParams& p, const DoubleArray& Fa, const DoubleArray& Ja) {
  auto F = matrices_from<Dim>(Fa, "F");
  auto Jp = scalars_from(Ja, Fa.shape(0), "Jp");
  std::vector<double> out(F.size());
  for (size_t i = 0; i < F.size(); ++i) out[i] = energy_density<Dim>(p, F[i], Jp[i]);
  return py::array_t<double>(out.size(), out.data());
}

template <int Dim>
py::array_t<double> stress_dim(const MaterialParams& p, const DoubleArray& Fa, const DoubleArray& Ja) {
  auto F = matrices_from<Dim>(Fa, "F");
  auto Jp = scalars_from(Ja, Fa.shape(0), "Jp");
  std::vector<Mat<Dim>> out(F.size());
  for (size_t i = 0; i < F.size(); ++i) out[i] = cauchy_stress<Dim>(p, F[i], Mat<Dim>::Zero(), Jp[i]);
  return matrices_to<Dim>(out);
}

// MaterialKind (one value per model), the model table for Python (mlsrk.materials generates
// its classes from it), material_params (the user's values → MaterialParams, checked) and
// may_join_mixture, the mixing rule (material_models.hpp).
void bind_material_models(py::module_& m) {
  py::enum_<MaterialKind> kinds(m, "MaterialKind");
  for (const MaterialModel& model : material_models()) kinds.value(model.name, model.kind);
  m.def("material_models", []() {
    py::list out;
    for (const MaterialModel& model : material_models()) {
      py::list params;
      for (const MaterialParamInfo& p : model.params) {
        py::dict d;
        d["name"] = p.name;
        d["required"] = std::isinf(p.default_value);
        d["default"] = p.optional && std::isnan(p.default_value) ? py::none()
                       : p.is_bool ? py::object(py::bool_(p.default_value != 0.0))
                                   : py::object(py::float_(p.default_value));
        d["lo"] = p.lo;
        d["hi"] = p.hi;
        d["lo_open"] = p.lo_open;
        d["hi_open"] = p.hi_open;
        d["unit"] = p.unit;
        d["doc"] = p.doc;
        d["kind"] = p.is_bool ? "bool" : "real";
        d["optional"] = p.optional;
        d["true_value"] = p.true_value;
        params.append(d);
      }
      py::dict d;
      d["name"] = model.name;
      d["paper"] = model.paper;
      d["kind"] = model.kind;
      d["plastic"] = is_plastic(model.kind);
      d["fluid"] = is_fluid(model.kind);
      d["flows"] = is_flowing(model.kind);
      d["granular"] = is_granular(model.kind);
      d["doc"] = model.doc;
      d["params"] = params;
      d["fluid_phases"] = model.fluid_phases;
      out.append(d);
    }
    return out;
  }, "The material model table (material_models.hpp): one dict per model.");
  m.def("material_params", [](const std::string& name, const std::vector<double>& values) {
    const MaterialModel* model = find_material_model(name);
    if (!model) throw py::value_error("unknown material model " + name);
    check_material(*model, values);
    return model->to_params(values);
  }, py::arg("model"), py::arg("values"),
     "MaterialParams of `model` from its parameters' values (NaN: unset), checked: ValueError "
     "naming the parameter, value and range.");
  m.def("may_join_mixture", &may_join_mixture, py::arg("mixture"), py::arg("phase"),
        "Whether a phase of kind `phase` may join a mixture of kind `mixture`.");
}

}  // namespace

void bind_materials(py::module_& m) {
  m.def("number_density_constants", [](int dim, double spacing, double a) {
    double C = 0.0, kappa = 0.0;
    if (dim == 2) number_density_constants<2>(spacing, a, C, kappa);
    else number_density_constants<3>(spacing, a, C, kappa);
    return py::make_tuple(C, kappa);
  }, py::arg("dim"), py::arg("spacing"), py::arg("a"),
  "C and κ of the number-density pressure (number_density.hpp) for the rest lattice.");
  bind_material_models(m);
  py::enum_<MixRule>(m, "MixRule")
      .value("Linear", MixRule::Linear)
      .value("Geometric", MixRule::Geometric)
      .value("Harmonic", MixRule::Harmonic);
  // One attribute per member (for_each_material_param, material_params.hpp); `lambda` is a
  // Python keyword: lambda_.
  py::class_<MaterialParams> params(m, "MaterialParams");
  params.def(py::init<>()).def("sound_speed", &MaterialParams::sound_speed)
      .def_property_readonly("granular", &MaterialParams::granular);
  m.attr("GRAIN_CONTACT_REACH") = GrainContact::reach;
  for_each_material_param([&](const char* name, auto member) {
    params.def_readwrite(std::string(name) == "lambda" ? "lambda_" : name, member);
  });

  m.def("signed_svd", [](const DoubleArray& F) {
    return dim_of(F) == 2 ? svd_dim<2>(F) : svd_dim<3>(F);
  }, py::arg("F"), "F = U diag(σ) Vᵀ with rotations U, V; returns (U, σ, V), σ_d < 0 when det F < 0.");
  m.def("return_mapping", [](const MaterialParams& p, const DoubleArray& F, const DoubleArray& Jp, double dt) {
    return dim_of(F) == 2 ? return_mapping_dim<2>(p, F, Jp, dt) : return_mapping_dim<3>(p, F, Jp, dt);
  }, py::arg("material"), py::arg("F"), py::arg("Jp"), py::arg("dt") = 1e-4,
     "Projects trial elastic deformation gradients; returns (F_e, J_p).");
  m.def("yield_function", [](const MaterialParams& p, const DoubleArray& F) {
    return dim_of(F) == 2 ? yield_dim<2>(p, F) : yield_dim<3>(p, F);
  }, py::arg("material"), py::arg("F"), "≤ 0 inside the yield surface, 0 on it; −inf for an elastic law (no yield surface).");
  m.def("energy_density", [](const MaterialParams& p, const DoubleArray& F, const DoubleArray& Jp) {
    return dim_of(F) == 2 ? energy_dim<2>(p, F, Jp) : energy_dim<3>(p, F, Jp);
  }, py::arg("material"), py::arg("F"), py::arg("Jp"), "Elastic energy per rest volume ψ(F_e) of any material (J/m^d).");
  m.def("cauchy_stress", [](const MaterialParams& p, const DoubleArray& F, const DoubleArray& Jp) {
    return dim_of(F) == 2 ? stress_dim<2>(p, F, Jp) : stress_dim<3>(p, F, Jp);
  }, py::arg("material"), py::arg("F"), py::arg("Jp"), "Elastic Cauchy stress σ(F_e) at rest (L = 0), Pa.");
  m.def("fluid_J_at_pressure", [](const MaterialParams& p, const DoubleArray& pressure) {
    py::array_t<double> out(pressure.size());
    auto w = out.mutable_data();
    for (py::ssize_t i = 0; i < pressure.size(); ++i) w[i] = fluid_J_at_pressure(p, pressure.data()[i]);
    return out;
  }, py::arg("material"), py::arg("pressure"),
     "The equation of state solved for J: the volume ratio at which a fluid carries `pressure` (Pa); ValueError for a material that is not a fluid.");
  m.def("mix_params", [](const MaterialParams& mix, const std::vector<MaterialParams>& materials,
                         const std::vector<double>& c) {
    if (c.size() != static_cast<size_t>(kMaxPhases))
      throw py::value_error("c must have " + std::to_string(kMaxPhases) + " entries");
    return mix_params(mix, materials, Concentration(c[0], c[1], c[2], c[3]));
  }, py::arg("mixture"), py::arg("materials"), py::arg("c"));
}

}  // namespace mlsrk::bind
