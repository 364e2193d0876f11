cosearch_add_test(scenarios/config scenario)
target_compile_definitions(scenarios_config_scenario_test PRIVATE
  COSEARCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
