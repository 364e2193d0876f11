# tasks: the spectrum and search learning tasks (learning::MultiAgentTask adapters over the
# radio slot engine and the search mission), their observations, shared by train and serve.
cosearch_add_module(NAME tasks
  SOURCES tasks.cpp
  DEPS config des radio mission learning
  LIBS fmt::fmt)
