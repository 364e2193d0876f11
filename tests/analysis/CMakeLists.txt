cosearch_add_test(analysis store)
cosearch_add_test(analysis run_writer)
cosearch_add_test(analysis processes)
cosearch_add_test(analysis processes_stress LABELS slow)
cosearch_add_test(analysis query)
cosearch_add_test(analysis merge)
target_compile_definitions(analysis_query_test PRIVATE
  COSEARCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# `cosearch query` exit codes (main maps InputError to 2): a file that is not a database, a
# missing file, and --help.
if(TARGET cosearch)
  add_test(NAME analysis_query_cli_text_file_exits_2 COMMAND sh -c
    "$<TARGET_FILE:cosearch> query ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt throughput; test $? -eq 2")
  add_test(NAME analysis_query_cli_missing_file_exits_2 COMMAND sh -c
    "$<TARGET_FILE:cosearch> query ${CMAKE_CURRENT_BINARY_DIR}/no-such.db throughput; test $? -eq 2")
  add_test(NAME analysis_query_cli_help_exits_0 COMMAND $<TARGET_FILE:cosearch> query --help)
  set_tests_properties(analysis_query_cli_text_file_exits_2 analysis_query_cli_missing_file_exits_2
    analysis_query_cli_help_exits_0 PROPERTIES LABELS unit)
endif()
cosearch_add_test(analysis sqlite_trace_store)
