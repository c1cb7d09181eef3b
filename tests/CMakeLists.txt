find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests mirror the folders: tests/core, tests/server, tests/worker; each
# folder's *_test.cpp files become one executable. Test suites named Slow* carry the
# ctest label "slow" instead of the folder label (ctest -LE slow skips them).
function(shearflow_test_folder folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  if(sources)
    add_executable(${folder}_tests ${sources})
    target_link_libraries(${folder}_tests PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
    target_compile_definitions(${folder}_tests PRIVATE
      SHEARFLOW_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
      SHEARFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    gtest_discover_tests(${folder}_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-Slow*"
      PROPERTIES LABELS ${folder})
    gtest_discover_tests(${folder}_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "Slow*"
      PROPERTIES LABELS slow)
  endif()
endfunction()

shearflow_test_folder(core shearflow_core shearflow_core_json)
shearflow_test_folder(analysis shearflow_analysis)
shearflow_test_folder(protocol shearflow_protocol)
if(TARGET shearflow_server)
  shearflow_test_folder(server shearflow_server)
endif()
if(TARGET shearflow_net)
  shearflow_test_folder(net shearflow_net)
endif()
if(TARGET shearflow_worker)
  shearflow_test_folder(worker shearflow_worker)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()

# libFuzzer targets (clang only), built by scripts/fuzz.sh.
option(SHEARFLOW_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
if(SHEARFLOW_FUZZ)
  add_subdirectory(fuzz)
endif()
# The load generator shearflow-load: a benchmark program, not a test.
if(TARGET shearflow_worker AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/load/CMakeLists.txt)
  add_subdirectory(load)
endif()
if(TARGET shearflow_worker AND TARGET shearflow-server)
  add_subdirectory(slurm)  # real Slurm daemons on this machine (root only)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/web/CMakeLists.txt)
  add_subdirectory(web)
endif()

# `shearflow bench --spec` times any spec: the Couette cell's too (it once crashed),
# without LAMMPS, whose bench input has no Couette cell, and says so.
if(TARGET shearflow)
  add_test(NAME cli.BenchTimesACouetteSpecAndSaysWhyLammpsDoesNot
           COMMAND sh -c "\"$1\" bench --spec \"$2\" --json --seconds 0.2 | grep -q \"'geometry' is couette\""
                   bench_test $<TARGET_FILE:shearflow>
                   ${PROJECT_SOURCE_DIR}/examples/bench/couette-dt0.04.json)
  set_tests_properties(cli.BenchTimesACouetteSpecAndSaysWhyLammpsDoesNot PROPERTIES LABELS cli)
endif()
