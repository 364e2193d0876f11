cosearch_add_test(scenarios scenario)
target_compile_definitions(scenarios_scenario_test PRIVATE COSEARCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cosearch_add_test(scenarios world)
cosearch_add_test(scenarios tasks)
cosearch_add_test(scenarios json_lines)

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
