# Helpers that keep every module built the same way (Abseil's absl_cc_library, ns-3's build_lib).

add_library(cosearch_warnings INTERFACE)
target_compile_options(cosearch_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(COSEARCH_WERROR)
  target_compile_options(cosearch_warnings INTERFACE -Werror)
endif()

add_library(cosearch_options INTERFACE)
if(COSEARCH_NATIVE)
  # AVX-512 / FMA where the machine has them. Never -ffast-math: traces must be bit-exact.
  target_compile_options(cosearch_options INTERFACE -march=native)
endif()
if(COSEARCH_SANITIZE)
  target_compile_options(cosearch_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(cosearch_options INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(cosearch_options INTERFACE COSEARCH_ENABLE_ASSERTS=1)
  # With the sanitizers GCC 12 reports Eigen's AVX-512 transposes (avx512fintrin.h,
  # `__m512d __Y = __Y`) as "used uninitialized"; the release build keeps the warning on.
  target_compile_options(cosearch_options INTERFACE $<$<CXX_COMPILER_ID:GNU>:-Wno-uninitialized>)
endif()
if(COSEARCH_FUZZ)
  # Every library is instrumented for coverage-guided fuzzing and checked by ASan/UBSan;
  # only the fuzz executables link libFuzzer's main.
  target_compile_options(cosearch_options INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  target_link_options(cosearch_options INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(cosearch_options INTERFACE COSEARCH_ENABLE_ASSERTS=1)
endif()
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  target_compile_definitions(cosearch_options INTERFACE COSEARCH_ENABLE_ASSERTS=1)
endif()
# Contract of bit-exact results: no FMA contraction that would differ between -march levels.
target_compile_options(cosearch_options INTERFACE -ffp-contract=off)

# cosearch_add_module(NAME radio SOURCES a.cpp b.cpp DEPS des [PUBLIC_LIBS ...])
# creates cosearch_radio with alias cosearch::radio. DEPS are other cosearch modules:
# this list is the layering contract.
function(cosearch_add_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;DEPS;LIBS" ${ARGN})
  set(target cosearch_${M_NAME})
  add_library(${target} STATIC ${M_SOURCES})
  add_library(cosearch::${M_NAME} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
  foreach(dep IN LISTS M_DEPS)
    target_link_libraries(${target} PUBLIC cosearch::${dep})
  endforeach()
  target_link_libraries(${target} PUBLIC ${M_LIBS} cosearch_options PRIVATE cosearch_warnings)
endfunction()

# cosearch_add_test(radio path_loss [LIBS ...]) builds tests/radio/path_loss_test.cpp as
# test binary radio_path_loss_test, linked against cosearch::radio, and registers its cases.
# A room of the top floor is named by its path: cosearch_add_test(scenarios/config scenario)
# builds tests/scenarios/config/scenario_test.cpp as scenarios_config_scenario_test, linked
# against cosearch::config.
function(cosearch_add_test module unit)
  cmake_parse_arguments(T "" "" "LIBS;LABELS" ${ARGN})
  string(REPLACE "/" "_" prefix ${module})
  get_filename_component(library ${module} NAME)
  set(target ${prefix}_${unit}_test)
  add_executable(${target} ${PROJECT_SOURCE_DIR}/tests/${module}/${unit}_test.cpp)
  target_link_libraries(${target} PRIVATE cosearch::${library} ${T_LIBS} GTest::gtest_main
    cosearch_warnings)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${target} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()
