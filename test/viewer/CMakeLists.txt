# hmcl-view tests: Python (unittest) with the viewer venv; they skip (ctest exit code 77) with the
# reason when the venv is missing or, for the browser test, when no Chromium can run.
if(NOT HMCL_VIEW_LAUNCHER OR NOT TARGET hmcl-sim OR NOT TARGET hmcl-odometry OR NOT TARGET hmcl-localize
   OR NOT TARGET hmcl-map-export)
  return()
endif()
set(viewer_data "${CMAKE_CURRENT_BINARY_DIR}/data")
set(viewer_venv "${HMCL_VIEW_VENV}")
set(run "${CMAKE_CURRENT_SOURCE_DIR}/run_viewer_test.sh")

add_test(NAME viewer_sim_log
  COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/make_sim_log.sh" $<TARGET_FILE:hmcl-sim> $<TARGET_FILE:hmcl-odometry>
          $<TARGET_FILE:hmcl-localize> "${CMAKE_SOURCE_DIR}" "${viewer_data}")
set_tests_properties(viewer_sim_log PROPERTIES FIXTURES_SETUP viewer_log TIMEOUT 300)

add_test(NAME viewer_recording
  COMMAND sh "${run}" "${viewer_venv}" "${CMAKE_CURRENT_SOURCE_DIR}/test_view_recording.py" "${HMCL_VIEW_LAUNCHER}"
          $<TARGET_FILE:hmcl-map-export> "${HMCL_VIEW_PYTHON_DIR}" "${viewer_data}" "${HMCL_SHARED_DATA_DIR}")
set_tests_properties(viewer_recording PROPERTIES FIXTURES_REQUIRED viewer_log SKIP_RETURN_CODE 77 TIMEOUT 600)

add_test(NAME viewer_browser
  COMMAND sh "${run}" "${viewer_venv}" "${CMAKE_CURRENT_SOURCE_DIR}/test_view_browser.py" "${HMCL_VIEW_LAUNCHER}"
          "${viewer_data}" "${CMAKE_CURRENT_BINARY_DIR}/artifacts")
set_tests_properties(viewer_browser PROPERTIES FIXTURES_REQUIRED viewer_log SKIP_RETURN_CODE 77 TIMEOUT 600
                     RUN_SERIAL TRUE)
