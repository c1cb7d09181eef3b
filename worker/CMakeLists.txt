# The pull worker: leases jobs over HTTP (net/), runs them with the core, streams samples
# and checkpoints through an on-disk spool.

add_library(shearflow_worker STATIC
  backoff.cpp
  job_runner.cpp
  server_api.cpp
  spool.cpp
  stop_signal.cpp
  progress_reporter.cpp
  worker.cpp
)
target_include_directories(shearflow_worker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shearflow_worker
  PUBLIC shearflow_core shearflow_core_json shearflow_protocol shearflow_net
         nlohmann_json::nlohmann_json
  PRIVATE Threads::Threads)

add_executable(shearflow-worker main.cpp)
target_link_libraries(shearflow-worker PRIVATE shearflow_worker)
