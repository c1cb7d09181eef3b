# The wire types of the worker protocol (docs/PROTOCOL.md) and its paths, shared by the
# server, the worker and the CLI: one definition of the lease and of every URL.
add_library(shearflow_protocol STATIC
  lease.cpp
  paths.cpp
)
target_include_directories(shearflow_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(shearflow_protocol PUBLIC nlohmann_json::nlohmann_json)
