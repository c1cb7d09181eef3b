# The simulation engine: depends on Eigen only.
add_library(shearflow_core STATIC
  spec.cpp
  spec_fields.cpp
  particle_system.cpp
  neighbor_list.cpp
  force_compute.cpp
  wall_drive.cpp
  packing.cpp
  observables.cpp
  checkpoint.cpp
  simulation.cpp
  export.cpp
)
target_include_directories(shearflow_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shearflow_core PUBLIC Eigen3::Eigen)

# JSON serialisation of the core's value types, for the layers that speak JSON.
add_library(shearflow_core_json STATIC json/spec_json.cpp)
target_include_directories(shearflow_core_json PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shearflow_core_json PUBLIC shearflow_core nlohmann_json::nlohmann_json)
add_subdirectory(analysis)
