# Counts heap allocations by replacing the global operator new/delete, for the tests that
# show a hot path allocates nothing (link it with LIBS cosearch_test_allocation_counter).
add_library(cosearch_test_allocation_counter STATIC support/allocation_counter.cpp)
target_include_directories(cosearch_test_allocation_counter PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cosearch_test_allocation_counter PRIVATE cosearch_warnings)

# One test binary per unit file: tests/<module>/<unit>_test.cpp (see cmake/CosearchHelpers.cmake).
# Each module's tests are listed in tests/<module>/CMakeLists.txt.
foreach(module des radio mission learning analysis scenarios)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

if(COSEARCH_FUZZ)
  add_subdirectory(fuzz)
endif()

# Layering: a source file may include only its own layer and the layers below it.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
  -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayering.cmake)
set_tests_properties(layering PROPERTIES LABELS unit)
# ...and the check itself must catch a violation: a fixture tree with one bad include per
# layer and per room rule of scenarios/, and a source file outside the rooms. The files are
# visited in sorted order within each layer, so the messages come in this order.
add_test(NAME layering_detects_violation COMMAND ${CMAKE_COMMAND}
  -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/layering_bad
  -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayering.cmake)
string(CONCAT layering_expected
  "layer 'core' includes 'des'"
  ".*layer 'radio' includes 'mission'"
  ".*layer 'learning' includes 'des'"
  ".*room 'scenarios/bench' includes room 'scenarios/cli'"
  ".*room 'scenarios/cli' includes a header outside the rooms"
  ".*room 'scenarios/cluster' includes room 'scenarios/cli'"
  ".*room 'scenarios/config' includes layer 'analysis'"
  ".*scenarios/loose.h: source file outside the rooms"
  ".*room 'scenarios/server' includes room 'scenarios/cli'"
  ".*room 'scenarios/server' includes room 'scenarios/bench'"
  ".*room 'scenarios/study' includes room 'scenarios/tasks'"
  ".*room 'scenarios/tasks' includes room 'scenarios/world'"
  ".*room 'scenarios/view' includes room 'scenarios/world'"
  ".*room 'scenarios/world' includes room 'scenarios/server'"
  ".*14 layering violation")
set_tests_properties(layering_detects_violation PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "${layering_expected}")

# Regression scenarios: each scenarios/regression/NAME.ini runs with its fixed seed and its
# summary rows must equal scenarios/regression/expected/NAME.csv. `make regression-update`
# rewrites the expected files on purpose.
file(GLOB regression_scenarios ${PROJECT_SOURCE_DIR}/scenarios/regression/*.ini)
foreach(ini IN LISTS regression_scenarios)
  get_filename_component(name ${ini} NAME_WE)
  add_test(NAME regression_${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/regression.sh $<TARGET_FILE:cosearch> ${ini}
      ${PROJECT_SOURCE_DIR}/scenarios/regression/expected/${name}.csv)
  set_tests_properties(regression_${name} PROPERTIES LABELS regression)
endforeach()

# `cosearch report`: every figure from a small database (runs, a tiny sweep and fake training
# rows from a fixture), --run, a database missing data, and foreign files exiting 2.
add_test(NAME report_figures COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report/report_test.sh
  $<TARGET_FILE:cosearch> ${PROJECT_SOURCE_DIR})
# Draws every figure with matplotlib (120 s and more on a loaded machine): slow.
set_tests_properties(report_figures PROPERTIES LABELS "report;slow" TIMEOUT 300)
