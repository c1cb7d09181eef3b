# shearflow-load: hundreds of simulated workers against one real shearflow-server.
# A benchmark program (docs/RELIABILITY.md), not a ctest entry.
add_executable(shearflow-load load_main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../integration/child_process.cpp)
target_include_directories(shearflow-load PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../integration)
target_link_libraries(shearflow-load PRIVATE shearflow_core_json shearflow_net shearflow_protocol
  Threads::Threads)
add_dependencies(shearflow-load shearflow-server)
