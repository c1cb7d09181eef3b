# The pull worker: leases jobs over HTTP, runs them with the core, streams samples and
# checkpoints through an on-disk spool. Also home of the HTTP client the CLI uses.
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is a compiled library; its .pc file carries the feature
# defines (OpenSSL, zlib, brotli) that the header must see to match the library's ABI.
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# https:// URLs and --ca-cert: the client checks the CA file with OpenSSL.
find_package(OpenSSL 1.1.1 REQUIRED)

add_library(shearflow_worker STATIC
  backoff.cpp
  http_client.cpp
  job_runner.cpp
  server_api.cpp
  spool.cpp
  stop_signal.cpp
  progress_reporter.cpp
  worker.cpp
)
target_include_directories(shearflow_worker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shearflow_worker
  PUBLIC shearflow_core shearflow_core_json shearflow_protocol nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::CPP_HTTPLIB OpenSSL::SSL OpenSSL::Crypto Threads::Threads)

add_executable(shearflow-worker main.cpp)
target_link_libraries(shearflow-worker PRIVATE shearflow_worker)
