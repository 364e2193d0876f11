# radio: path loss, fading, jammers, SINR / RSSI / rate, the spectrum slot handlers (SPEC §4).
cosearch_add_module(NAME radio
  SOURCES channel_model.cpp config.cpp
  DEPS des
  LIBS fmt::fmt)
