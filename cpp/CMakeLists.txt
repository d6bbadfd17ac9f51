# The core library: one concept per file, instantiated for 2D and 3D.
add_library(mlsrk_core STATIC
  src/neighbor_grid.cpp
  src/neighbor_skin.cpp
  src/correction.cpp
  src/fused_correction.cpp
  src/pair_table.cpp
  src/shape_functions.cpp
  src/phase_field.cpp
  src/solver.cpp
  src/implicit_step.cpp
)
target_include_directories(mlsrk_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mlsrk_core PUBLIC Eigen3::Eigen)
if(OpenMP_CXX_FOUND)
  target_link_libraries(mlsrk_core PUBLIC OpenMP::OpenMP_CXX)
endif()
# Bit-identical results for any thread count need IEEE semantics: no -ffast-math, no
# contraction differences between code paths.
target_compile_options(mlsrk_core PUBLIC $<$<CXX_COMPILER_ID:GNU,Clang>:-O3 -ffp-contract=off -Wall>)
target_compile_definitions(mlsrk_core PUBLIC EIGEN_DONT_PARALLELIZE)
# MLSRK_NATIVE: vector units of the build machine. -ffp-contract=off above still holds for
# mlsrk's code, but Eigen's products use FMA instructions where the CPU has them, so native
# and portable builds agree to round-off (each is bit-identical across thread counts).
if(MLSRK_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native MLSRK_HAS_MARCH_NATIVE)
  if(MLSRK_HAS_MARCH_NATIVE)
    target_compile_options(mlsrk_core PUBLIC -march=native)
  else()
    message(WARNING "mlsrk: MLSRK_NATIVE=ON but the compiler does not take -march=native")
  endif()
endif()
message(STATUS "mlsrk: MLSRK_NATIVE=${MLSRK_NATIVE}")

if(MLSRK_BUILD_PYTHON)
  add_subdirectory(src/bindings)
endif()
if(MLSRK_BUILD_TESTS)
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()
