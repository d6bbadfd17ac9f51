// Per-particle fields (particles.hpp): for_each_field visits every member of ParticleData
// once (the list bindings, frames, checkpoints and reordering iterate), with distinct
// names, and permute() reorders every field.
#include <set>
#include <string>

#include "check.hpp"
#include "mlsrk/core/particles.hpp"

using namespace mlsrk;

template <int Dim>
void check_dim() {
  mlsrk::test::ScopedContext ctx(mlsrk::test::format("%dD", Dim));
  ParticleData<Dim> p;
  for (int i = 0; i < 5; ++i) p.append(Vec<Dim>::Constant(i), Vec<Dim>::Constant(-i), 1.0 + i, 1000.0, i);
  // Every member is a std::vector: the visited bytes are the whole struct.
  std::set<std::string> names;
  std::set<const void*> arrays;
  size_t bytes = 0;
  for_each_field(p, [&](const ParticleFieldInfo& info, auto& v) {
    CHECK(names.insert(info.name).second);
    CHECK(arrays.insert(&v).second);
    CHECK(v.size() == 5);
    CHECK(*info.doc != '\0');
    bytes += sizeof(v);
  });
  CHECK_MSG(bytes == sizeof(ParticleData<Dim>),
            mlsrk::test::format("visited %zu of %zu bytes", bytes, sizeof(ParticleData<Dim>)));
  for (const auto& info : derived_field_table()) CHECK(names.insert(info.name).second);

  // permute moves every field: after reversing, particle 0 holds what particle 4 held.
  p.permute({4, 3, 2, 1, 0});
  CHECK(p.x[0][0] == 4.0 && p.u[0][0] == -4.0 && p.V[0] == 5.0 && p.V0[0] == 5.0);
  CHECK(p.m[0] == 5000.0 && p.material[0] == 4 && p.id[0] == 4);
}

int main() {
  check_dim<2>();
  check_dim<3>();
  return mlsrk::test::report("test_particle_fields");
}
