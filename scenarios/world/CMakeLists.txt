# world: the assembly of one episode over the kernel (radio slots, search cycles, uploads),
# its recorder into the results store, and the learned policies read from checkpoints.
cosearch_add_module(NAME world
  SOURCES learned_policies.cpp world.cpp
  DEPS config tasks des radio mission learning analysis
  LIBS fmt::fmt)

# Runs store the build's git revision and the CLI prints it with --version: git_revision()
# is generated at every build (cmake/GitRevision.cmake), so it follows commits and edits
# made after configuring.
set(revision_cpp ${CMAKE_CURRENT_BINARY_DIR}/git_revision.cpp)
execute_process(COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${revision_cpp}
  -P ${PROJECT_SOURCE_DIR}/cmake/GitRevision.cmake)
add_custom_target(cosearch_git_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${revision_cpp}
    -P ${PROJECT_SOURCE_DIR}/cmake/GitRevision.cmake
  BYPRODUCTS ${revision_cpp}
  COMMENT "git revision")
target_sources(cosearch_world PRIVATE ${revision_cpp})
add_dependencies(cosearch_world cosearch_git_revision)
