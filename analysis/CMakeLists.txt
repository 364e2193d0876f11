# analysis: the SQLite results store (schema, run writer, trace sink, views, query API).
# Depends on des (and later learning, for the trace-store interface) only: it never sees
# radio or mission; the assembly in scenarios fills its plain row structs.
cosearch_add_module(NAME analysis
  SOURCES event_recorder.cpp json_writer.cpp merge.cpp query.cpp run_writer.cpp schema.cpp sqlite.cpp sqlite_trace_store.cpp
    store.cpp
  DEPS des learning
  LIBS SQLite::SQLite3 fmt::fmt)
