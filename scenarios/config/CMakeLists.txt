# config: the scenario reader, its key tables and validation. It includes nothing above the
# model's own config aggregates (des, radio, mission), so the parser (and its fuzzer) never
# pull in the learner or the results store.
cosearch_add_module(NAME config
  SOURCES scenario.cpp
  DEPS des radio mission
  LIBS fmt::fmt)
