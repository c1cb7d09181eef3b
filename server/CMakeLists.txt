# The job server: event store and projections over SQLite, HTTP API over cpp-httplib.
find_package(SQLite3 REQUIRED)
# HTTPS (--tls-cert, --tls-key): the certificate checks call OpenSSL directly.
find_package(OpenSSL 1.1.1 REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is a compiled library; its .pc file carries the defines
# (OpenSSL, zlib, brotli support) that its ABI was built with.
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# simdjson: the sample uploads, the hottest input, read about ten times faster than by
# nlohmann (server/sample_upload.hpp).
pkg_check_modules(SIMDJSON REQUIRED IMPORTED_TARGET simdjson)

add_library(shearflow_server STATIC
  aggregate_projection.cpp
  aggregate_queries.cpp
  aggregate_routes.cpp
  api_json.cpp
  configuration_route.cpp
  events.cpp
  group_commit.cpp
  http_api.cpp
  job_records.cpp
  keep_alive_server.cpp
  lease_table.cpp
  sample_rows.cpp
  sample_upload.cpp
  routes/couette_routes.cpp
  routes/glass_routes.cpp
  routes/linearization_routes.cpp
  routes/points_route.cpp
  routes/profile_routes.cpp
  routes/route_support.cpp
  routes/shear_wave_routes.cpp
  routes/table.cpp
  routes/temperature_routes.cpp
  routes/yield_routes.cpp
  lease_sweeper.cpp
  progress_meter.cpp
  projector.cpp
  request_metrics.cpp
  schema_migrator.cpp
  sha256.cpp
  sqlite_db.cpp
  sqlite_reader_pool.cpp
  status_report.cpp
  store.cpp
  sweep_expansion.cpp
  tls_certificate.cpp
  token_auth.cpp
  upload_checks.cpp
)
target_include_directories(shearflow_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shearflow_server
  PUBLIC shearflow_core shearflow_core_json shearflow_analysis shearflow_protocol shearflow_schema nlohmann_json::nlohmann_json
         Threads::Threads
  PRIVATE SQLite::SQLite3 PkgConfig::CPP_HTTPLIB PkgConfig::SIMDJSON OpenSSL::SSL OpenSSL::Crypto)

add_executable(shearflow-server main.cpp)
target_link_libraries(shearflow-server PRIVATE shearflow_server)

# Latency of the aggregate routes at the paper's sweep size (not a test; see README).
add_executable(shearflow-aggregate-bench bench/aggregate_bench.cpp)
target_link_libraries(shearflow-aggregate-bench PRIVATE shearflow_server)

# tcmalloc (gperftools' minimal one) as the server's allocator: every request allocates
# (its JSON, its strings) on one of hundreds of connection threads, where glibc's malloc
# took a sixth of the server's CPU at 500 workers; jemalloc did as well there but made
# the t_l table's large vectors 2.3 times slower (docs/RELIABILITY.md). Not with a
# sanitizer, which brings its own allocator.
option(SHEARFLOW_TCMALLOC "Link the server with tcmalloc (Debian's libgoogle-perftools-dev)" ON)
if(SHEARFLOW_TCMALLOC AND NOT SHEARFLOW_SANITIZE AND NOT SHEARFLOW_TSAN)
  pkg_check_modules(TCMALLOC REQUIRED IMPORTED_TARGET libtcmalloc_minimal)
  foreach(program shearflow-server shearflow-aggregate-bench)
    target_link_libraries(${program} PRIVATE PkgConfig::TCMALLOC)
  endforeach()
endif()
