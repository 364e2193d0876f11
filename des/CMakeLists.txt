cosearch_add_module(NAME des
  SOURCES error.cpp kernel.cpp periodic.cpp random.cpp time.cpp trace_level.cpp
  DEPS core
  LIBS fmt::fmt)
