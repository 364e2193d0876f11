cosearch_add_test(scenarios scenario)
target_compile_definitions(scenarios_scenario_test PRIVATE COSEARCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cosearch_add_test(scenarios world)
cosearch_add_test(scenarios tasks)
