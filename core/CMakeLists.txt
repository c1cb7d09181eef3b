# The simulation engine: depends on Eigen only.
add_library(shearflow_core STATIC
  spec.cpp
  spec_fields.cpp
  run_end.cpp
  particle_system.cpp
  neighbor_list.cpp
  pair_incidence.cpp
  force_compute.cpp
  wall_drive.cpp
  packing.cpp
  observables.cpp
  checkpoint.cpp
  simulation.cpp
  bulk_thermostat.cpp
  glass_protocol.cpp
  export.cpp
  couette_neighbor_list.cpp
  couette_forces.cpp
  couette_packing.cpp
  couette_observables.cpp
  ring_drive.cpp
  couette_checkpoint.cpp
  couette_simulation.cpp
)
target_include_directories(shearflow_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shearflow_core PUBLIC Eigen3::Eigen)
# The force loop's SIMD kernels, each compiled for its instruction set and chosen at
# run time. No FMA contraction in the force loop, so every kernel gives the same bits.
# (GCC 12 flags its own _mm*_undefined_pd inside gathers and sqrt as maybe-uninitialized.)
set_source_files_properties(force_compute.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(shearflow_core PRIVATE pair_kernel_avx2.cpp pair_kernel_avx512.cpp)
  set_source_files_properties(pair_kernel_avx2.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx2;-ffp-contract=off;-Wno-maybe-uninitialized")
  set_source_files_properties(pair_kernel_avx512.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-ffp-contract=off;-Wno-maybe-uninitialized")
  set_source_files_properties(force_compute.cpp PROPERTIES
    COMPILE_DEFINITIONS SHEARFLOW_X86_KERNELS=1)
endif()

# JSON serialisation of the core's value types, for the layers that speak JSON.
add_library(shearflow_core_json STATIC json/spec_json.cpp)
target_include_directories(shearflow_core_json PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shearflow_core_json PUBLIC shearflow_core nlohmann_json::nlohmann_json)
add_subdirectory(analysis)

# Micro-benchmarks of the force loop and the neighbour list (a program, not a test).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(shearflow-kernel-bench bench/kernel_bench.cpp)
  target_link_libraries(shearflow-kernel-bench PRIVATE shearflow_core benchmark::benchmark)
endif()
