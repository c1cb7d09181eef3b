# libFuzzer targets (clang only): the spec/sweep JSON parser, the checkpoint decoder and
# the fast reader of sample uploads.
# Built by scripts/fuzz.sh; not part of the default build and not ctest entries.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "SHEARFLOW_FUZZ needs clang (libFuzzer); the fuzz targets are skipped")
  return()
endif()

set(SHEARFLOW_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g)

function(shearflow_fuzz_target name)
  add_executable(${name} ${ARGN})
  target_compile_options(${name} PRIVATE ${SHEARFLOW_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${SHEARFLOW_FUZZ_FLAGS})
endfunction()

# The sweep expansion is compiled in directly: the server library would bring SQLite
# and HTTP along for two small files.
shearflow_fuzz_target(fuzz_spec_json fuzz_spec_json.cpp
  ${PROJECT_SOURCE_DIR}/server/sweep_expansion.cpp ${PROJECT_SOURCE_DIR}/server/sha256.cpp)
target_include_directories(fuzz_spec_json PRIVATE ${PROJECT_SOURCE_DIR}/server)
target_link_libraries(fuzz_spec_json PRIVATE shearflow_core_json)

shearflow_fuzz_target(fuzz_checkpoint fuzz_checkpoint.cpp)
target_link_libraries(fuzz_checkpoint PRIVATE shearflow_core)

# The server's simdjson reader of sample uploads against the general path; the one file
# compiled in, as above.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SIMDJSON REQUIRED IMPORTED_TARGET simdjson)
shearflow_fuzz_target(fuzz_sample_upload fuzz_sample_upload.cpp
  ${PROJECT_SOURCE_DIR}/server/sample_upload.cpp)
target_include_directories(fuzz_sample_upload PRIVATE ${PROJECT_SOURCE_DIR}/server)
target_link_libraries(fuzz_sample_upload PRIVATE shearflow_core_json PkgConfig::SIMDJSON)

add_executable(make_checkpoint_seed make_checkpoint_seed.cpp)
target_link_libraries(make_checkpoint_seed PRIVATE shearflow_core)
