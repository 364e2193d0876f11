# bench: every benchmark (`cosearch bench NAME`). Each module's benchmark is
# bench_<module>.cpp, registered in bench.cpp.
cosearch_add_module(NAME bench
  SOURCES bench.cpp bench_cosim.cpp bench_des.cpp bench_learner.cpp bench_mission.cpp
    bench_radio.cpp bench_server.cpp bench_store.cpp
  DEPS server session world tasks config des radio mission learning analysis
  LIBS Boost::headers fmt::fmt Threads::Threads)

# `bench des --ns3`: the hold model on ns-3's schedulers, when CMake found ns-3
# (COSEARCH_NS3, cmake/CosearchNs3.cmake); without it, --ns3 says what to install.
if(COSEARCH_HAVE_NS3)
  target_sources(cosearch_bench PRIVATE bench_des_ns3.cpp)
  target_link_libraries(cosearch_bench PRIVATE cosearch::ns3_core)
  target_compile_definitions(cosearch_bench PRIVATE COSEARCH_HAVE_NS3=1)
endif()
