# The local command line: run, export, bench, and the client commands.
file(GLOB SHEARFLOW_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(shearflow ${SHEARFLOW_CLI_SOURCES})
target_link_libraries(shearflow PRIVATE shearflow_core shearflow_core_json)
if(TARGET shearflow_worker)
  target_link_libraries(shearflow PRIVATE shearflow_worker shearflow_net shearflow_protocol)
endif()
