cosearch_add_test(scenarios/study study_file)
target_compile_definitions(scenarios_study_study_file_test PRIVATE
  COSEARCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# `cosearch study`: killed and restarted it runs each cell once; SIGINT keeps finished cells;
# two shards merged equal the one-process study.
add_test(NAME cli_study COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_study.sh
  $<TARGET_FILE:cosearch> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_study PROPERTIES LABELS cli TIMEOUT 300)
