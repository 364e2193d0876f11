cosearch_add_test(analysis store)
cosearch_add_test(analysis run_writer)
cosearch_add_test(analysis processes)
cosearch_add_test(analysis query)
target_compile_definitions(analysis_query_test PRIVATE
  COSEARCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
