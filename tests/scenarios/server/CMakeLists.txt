# `cosearch serve` (scenarios/server): protocol, session state machine, the server over TCP
# with a C++ client, and the Python client end to end and under load. Label: server.
# Each test links only the room it tests: the codec and the session need no sockets.
cosearch_add_test(scenarios/server protocol LABELS server)
target_link_libraries(scenarios_server_protocol_test PRIVATE cosearch::session)
cosearch_add_test(scenarios/server session LABELS server)
# The seed-rule test plays episodes through the world (cosearch run) beside the session.
target_link_libraries(scenarios_server_session_test PRIVATE cosearch::session cosearch::world)
cosearch_add_test(scenarios/server tcp LABELS server)
cosearch_add_test(scenarios/server allocation LABELS server
  LIBS cosearch::session cosearch_test_allocation_counter)

# The in-process side of the Python tests (same task construction and action rule).
add_executable(server_reference reference_main.cpp)
target_link_libraries(server_reference PRIVATE cosearch::tasks cosearch_warnings)
set_target_properties(server_reference PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# Python tests run with Debian's interpreter (it has numpy).
set(COSEARCH_TEST_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy for the server tests")
foreach(script python_e2e load)
  add_test(NAME server_${script}
    COMMAND ${COSEARCH_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${script}_test.py
      $<TARGET_FILE:cosearch> $<TARGET_FILE:server_reference> ${PROJECT_SOURCE_DIR})
  set_tests_properties(server_${script} PROPERTIES LABELS server TIMEOUT 60)
endforeach()
# The load test runs for ~13 s: slow.
set_tests_properties(server_load PROPERTIES LABELS "server;slow")
# The throughput command runs to the end (a smoke run: no rate is checked, CI machines vary).
add_test(NAME server_bench_client_smoke
  COMMAND ${COSEARCH_TEST_PYTHON} ${PROJECT_SOURCE_DIR}/analysis/python/examples/bench_client.py
    --cosearch $<TARGET_FILE:cosearch> --seconds 0.1 --protocols compact,json --json)
set_tests_properties(server_bench_client_smoke PROPERTIES LABELS "server;slow" TIMEOUT 120)
if(COSEARCH_SANITIZE)
  # ASan keeps freed memory in quarantine (up to 256 MB) by design, so resident memory is no
  # measure of leaks there; LeakSanitizer checks the server at exit instead.
  set_tests_properties(server_load PROPERTIES ENVIRONMENT COSEARCH_RSS_SLACK_KB=524288)
endif()
