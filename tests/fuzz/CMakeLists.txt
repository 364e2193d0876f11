# libFuzzer targets (clang only): cmake -DCMAKE_CXX_COMPILER=clang++ -DCOSEARCH_FUZZ=ON
# The scenario fuzzer builds the store's sources itself rather than linking cosearch::analysis,
# which would pull in the learner (Eigen, OpenMP) that the parser never touches.
set(store_sources event_recorder.cpp json_writer.cpp query.cpp run_writer.cpp schema.cpp sqlite.cpp store.cpp)
list(TRANSFORM store_sources PREPEND ${PROJECT_SOURCE_DIR}/analysis/)
add_executable(fuzz_scenario scenario_fuzz.cpp ${PROJECT_SOURCE_DIR}/scenarios/scenario.cpp
  ${store_sources})
target_link_libraries(fuzz_scenario PRIVATE cosearch::radio cosearch::mission SQLite::SQLite3
  fmt::fmt)
target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer)

# The decoder and dispatcher only: the Asio server (C++20 coroutines) does not build with
# clang 14 (LLVM 14 coroutine codegen bug), and the fuzzer needs no sockets.
add_executable(fuzz_protocol protocol_fuzz.cpp
  ${PROJECT_SOURCE_DIR}/scenarios/scenario.cpp ${PROJECT_SOURCE_DIR}/scenarios/tasks.cpp
  ${PROJECT_SOURCE_DIR}/scenarios/server/json.cpp ${PROJECT_SOURCE_DIR}/scenarios/server/protocol.cpp
  ${PROJECT_SOURCE_DIR}/scenarios/server/session.cpp)
target_link_libraries(fuzz_protocol PRIVATE cosearch::radio cosearch::mission cosearch::analysis
  cosearch::learning)
target_link_options(fuzz_protocol PRIVATE -fsanitize=fuzzer)
