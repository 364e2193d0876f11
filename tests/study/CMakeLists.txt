cosearch_add_test(study study_file)
target_compile_definitions(study_study_file_test PRIVATE COSEARCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
