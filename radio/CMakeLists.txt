# radio: path loss, fading, jammers, SINR / RSSI / rate, the spectrum slot handlers (MODEL §4).
cosearch_add_module(NAME radio
  SOURCES assignment.cpp channel_model.cpp channel_policy.cpp config.cpp jammer.cpp slot_engine.cpp
  DEPS des
  LIBS fmt::fmt)
