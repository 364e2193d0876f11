# study: `cosearch study` files expanded into training and evaluation cells, each run as a
# child process into its own part database and merged by the one writer (docs/STUDY.md).
cosearch_add_module(NAME study
  SOURCES study_file.cpp runner.cpp
  DEPS config analysis mission radio des)
