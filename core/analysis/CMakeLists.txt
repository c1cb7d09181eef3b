# Pure analysis numerics on samples (ensemble averages, Delta(t), t_l(u) and its
# power-law fit, shear-wave speed, yield stress, Delta T): no I/O, no JSON.
# Uses the core's header-only value types (sample.hpp, spec.hpp) and Eigen.
add_library(shearflow_analysis STATIC
  statistics.cpp
  seed_groups.cpp
  ensemble.cpp
  nonlinearity.cpp
  power_law_fit.cpp
  linearization_table.cpp
  shear_wave.cpp
  yield_stress.cpp
  temperature_difference.cpp
  structural_relaxation.cpp
  vogel_fulcher_fit.cpp
  glass_table.cpp
  couette_profiles.cpp
)
target_include_directories(shearflow_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(shearflow_analysis PUBLIC Eigen3::Eigen)
