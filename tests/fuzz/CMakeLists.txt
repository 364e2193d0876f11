# libFuzzer targets (clang only): cmake -DCMAKE_CXX_COMPILER=clang++ -DCOSEARCH_FUZZ=ON
add_executable(fuzz_scenario scenario_fuzz.cpp ${PROJECT_SOURCE_DIR}/scenarios/scenario.cpp)
target_link_libraries(fuzz_scenario PRIVATE cosearch::radio cosearch::mission cosearch::analysis)
target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer)
