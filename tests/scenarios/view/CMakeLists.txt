# The view room (scenarios/view): its data against the database and the live feed (unit),
# the server's refusals (fast) and a 32-client soak (slow), and the page in headless
# Chromium, replaying a database and following a live run (slow; skipped without chromium).
cosearch_add_test(scenarios/view episode LABELS view LIBS cosearch::world)

set(COSEARCH_TEST_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy for the server tests")
add_test(NAME view_refusals
  COMMAND ${COSEARCH_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/robustness_test.py
    $<TARGET_FILE:cosearch> ${PROJECT_SOURCE_DIR})
set_tests_properties(view_refusals PROPERTIES LABELS view TIMEOUT 60)
add_test(NAME view_soak
  COMMAND ${COSEARCH_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/robustness_test.py
    $<TARGET_FILE:cosearch> ${PROJECT_SOURCE_DIR} --soak 10 --clients 32)
set_tests_properties(view_soak PROPERTIES LABELS "view;slow" TIMEOUT 120)

foreach(mode replay live)
  add_test(NAME view_browser_${mode}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.sh $<TARGET_FILE:cosearch>
      ${PROJECT_SOURCE_DIR} ${mode} ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(view_browser_${mode} PROPERTIES LABELS "view;slow" TIMEOUT 400
    SKIP_RETURN_CODE 77)
endforeach()
