# The dashboard's end-to-end test (label "web"): Node drives Debian's chromium through
# playwright-core against a real shearflow-server serving web/public and a real
# shearflow-worker (and the shearflow CLI, for a Couette checkpoint).
# run_dashboard_test.sh installs what is missing first (Node, npm, web/'s packages,
# chromium); screenshots land in this folder's build dir.
if(TARGET shearflow-server AND TARGET shearflow-worker AND TARGET shearflow)
  add_test(NAME web.dashboard
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_dashboard_test.sh
            --bin-dir $<TARGET_FILE_DIR:shearflow-server>
            --out ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(web.dashboard PROPERTIES LABELS web TIMEOUT 600)
endif()
