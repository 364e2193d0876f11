# One test binary per unit file: tests/<module>/<unit>_test.cpp (see cmake/CosearchHelpers.cmake).
# Each module's tests are listed in tests/<module>/CMakeLists.txt.
foreach(module des radio mission learning analysis scenarios)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# Layering: a source file may include only its own layer and the layers below it.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
  -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayering.cmake)
set_tests_properties(layering PROPERTIES LABELS unit)
# ...and the check itself must catch a violation (a fixture tree with two bad includes).
add_test(NAME layering_detects_violation COMMAND ${CMAKE_COMMAND}
  -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/layering_bad
  -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayering.cmake)
set_tests_properties(layering_detects_violation PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "layer 'radio' includes 'mission'.*layer 'learning' includes 'des'.*2 layering violation")
