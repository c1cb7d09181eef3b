# Workers on a real single-node Slurm (tests/slurm/slurm_up.sh): one ctest entry, since
# the daemons come up once for all its tests. It runs as root (CI) and skips otherwise.
add_executable(slurm_tests slurm_test.cpp ../integration/child_process.cpp
  ../integration/cluster.cpp)
target_include_directories(slurm_tests PRIVATE ../integration)
target_link_libraries(slurm_tests PRIVATE shearflow_worker GTest::gtest)
target_compile_definitions(slurm_tests PRIVATE
  SHEARFLOW_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  SHEARFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SHEARFLOW_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
add_dependencies(slurm_tests shearflow shearflow-server shearflow-worker)
add_test(NAME slurm.Workers COMMAND slurm_tests)
set_tests_properties(slurm.Workers PROPERTIES LABELS "slurm;slow" TIMEOUT 1200
  SKIP_REGULAR_EXPRESSION "Slurm tests skipped")
