# server: `cosearch serve` (PROTOCOL.md). Two targets: `session` (JSON, the protocol codec,
# the per-connection state machine over the tasks; no sockets, so the protocol fuzzer links
# it with clang) and `server` (the Asio TCP server over sessions).
cosearch_add_module(NAME session
  SOURCES json.cpp protocol.cpp session.cpp
  DEPS config tasks des learning
  LIBS fmt::fmt)
cosearch_add_module(NAME server
  SOURCES server.cpp
  DEPS session config tasks des
  LIBS Boost::headers fmt::fmt Threads::Threads)
