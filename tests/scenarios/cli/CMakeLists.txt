# The command line end to end: views agree with the printed table, runs are reproducible,
# bad input exits 2 and writes nothing, a killed run leaves no partial rows.
foreach(script cli_run_views cli_determinism cli_bad_input cli_killed_run cli_sweep cli_train)
  add_test(NAME ${script} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh
    $<TARGET_FILE:cosearch> ${PROJECT_SOURCE_DIR})
  set_tests_properties(${script} PROPERTIES LABELS cli)
endforeach()

# `bench des --ns3`: with ns-3 every ns3_* case and ratio appears; without it, a clear error
# naming libns3-dev and exit 2 (COSEARCH_NS3, cmake/CosearchNs3.cmake).
if(COSEARCH_HAVE_NS3)
  set(cli_bench_ns3_mode ns3)
else()
  set(cli_bench_ns3_mode no-ns3)
endif()
add_test(NAME cli_bench_ns3 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_bench_ns3.sh
  $<TARGET_FILE:cosearch> ${cli_bench_ns3_mode})
set_tests_properties(cli_bench_ns3 PROPERTIES LABELS cli TIMEOUT 30)
