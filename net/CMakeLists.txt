# The HTTP client of the worker, the CLI and the load generator: one blocking
# keep-alive connection to the server, over http:// or https:// (OpenSSL).
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is a compiled library; its .pc file carries the feature
# defines (OpenSSL, zlib, brotli) that the header must see to match the library's ABI.
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# --ca-cert: the client checks the CA file with OpenSSL.
find_package(OpenSSL 1.1.1 REQUIRED)

add_library(shearflow_net STATIC http_client.cpp)
target_include_directories(shearflow_net PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(shearflow_net
  PRIVATE PkgConfig::CPP_HTTPLIB OpenSSL::SSL OpenSSL::Crypto nlohmann_json::nlohmann_json)
