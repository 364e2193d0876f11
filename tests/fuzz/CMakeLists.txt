# libFuzzer targets (clang only): cmake -DCMAKE_CXX_COMPILER=clang++ -DCOSEARCH_FUZZ=ON
# Each links the room it fuzzes. The scenario reader's room (config) depends on des, radio
# and mission only, so the parser fuzzer pulls in neither the store nor the learner.
add_executable(fuzz_scenario scenario_fuzz.cpp)
target_link_libraries(fuzz_scenario PRIVATE cosearch::config)
target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer)

# The decoder and dispatcher only (cosearch::session): the Asio server (C++20 coroutines,
# cosearch::server) does not build with clang 14 (LLVM 14 coroutine codegen bug), and the
# fuzzer needs no sockets.
add_executable(fuzz_protocol protocol_fuzz.cpp)
target_link_libraries(fuzz_protocol PRIVATE cosearch::session)
target_link_options(fuzz_protocol PRIVATE -fsanitize=fuzzer)
