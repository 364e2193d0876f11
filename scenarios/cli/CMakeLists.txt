# cli: the `cosearch` command line: main, the command table, option parsing, progress on
# stderr, and one file per command (cmd_<name>.cpp).
cosearch_add_module(NAME cli
  SOURCES cli.cpp cmd_query.cpp cmd_report.cpp cmd_run.cpp cmd_serve.cpp cmd_sweep.cpp
    cmd_train.cpp cmd_study.cpp cmd_merge.cpp cmd_export.cpp cmd_view.cpp interrupt.cpp json_lines.cpp options.cpp progress.cpp
    train_view.cpp
  DEPS cluster study bench server session view world tasks config des radio mission learning analysis
  LIBS Boost::program_options fmt::fmt Threads::Threads)

# `cosearch report` runs the source tree's analysis/report.py (Python + matplotlib).
set_source_files_properties(cmd_report.cpp PROPERTIES COMPILE_DEFINITIONS
  COSEARCH_REPORT_SCRIPT="${PROJECT_SOURCE_DIR}/analysis/report.py")

add_executable(cosearch main.cpp)
target_link_libraries(cosearch PRIVATE cosearch::cli cosearch_warnings)
target_compile_definitions(cosearch PRIVATE COSEARCH_VERSION="${PROJECT_VERSION}")
