#pragma once
// What a per-particle field is, for the tables that I/O, Python access and the docs
// iterate: the state fields of ParticleData (particles.hpp, for_each_field) and the
// fields the solver derives each step (derived_field_table). Frames are the results files
// (python/mlsrk/output.py), checkpoints the exact restart state (python/mlsrk/checkpoint.py).
#include <vector>

namespace mlsrk {

// Per-particle shape: a number, d components, d×d (column-major), kMaxPhases components.
enum class FieldShape : int { Scalar = 0, Vector = 1, Matrix = 2, Phases = 3 };
// When results files hold the field: always, in scenes with a plastic material, in
// scenes with a mixture or a phase field.
enum class FieldWhen : int { Always = 0, Plastic = 1, Mixture = 2 };

struct ParticleFieldInfo {
  const char* name;        // the core's view (Solver2d.<name>) and checkpoint dataset
  const char* frame_name;  // name in results files; "" when frames do not hold it
  FieldShape shape;
  const char* unit;        // SI; "m^d": m³ in 3D, m² (per unit depth) in 2D; "1": a ratio
  const char* doc;
  bool checkpoint = true;  // part of the evolving state a checkpoint restores
  FieldWhen when = FieldWhen::Always;
  bool positive = false;   // must stay > 0 (checked before stepping and when loading)
};

// Fields the solver computes from the state (not saved: recomputed at the next step).
inline const std::vector<ParticleFieldInfo>& derived_field_table() {
  static const std::vector<ParticleFieldInfo> table = {
      {"pressure", "pressure", FieldShape::Scalar, "Pa",
       "−tr(σ)/d of the last step, mean compressive stress", false},
      {"J", "J", FieldShape::Scalar, "1", "det F, volume ratio to the rest volume", false},
      {"force", "", FieldShape::Vector, "N",
       "internal force f_i = −Σ_j σ_j ∇N_i(x_j) V_j (compute_forces; N/m in 2D)", false},
      {"lumped_mass", "", FieldShape::Scalar, "kg",
       "lumped mass Σ_j N_i(x_j) m_j, a diagnostic (compute_forces; kg/m in 2D)", false},
  };
  return table;
}

}  // namespace mlsrk
