# scenarios: the composition root. It alone knows every concrete type.
# Each module's benchmark lives here as bench_<module>.cpp, registered in bench.cpp.
set(COSEARCH_SCENARIO_SOURCES
  bench.cpp
  bench_cosim.cpp
  bench_des.cpp
  bench_learner.cpp
  bench_mission.cpp
  bench_radio.cpp
  bench_store.cpp
  cli.cpp
  cmd_run.cpp
  cmd_sweep.cpp
  cmd_train.cpp
  learned_policies.cpp
  options.cpp
  scenario.cpp
  tasks.cpp
  world.cpp
  cmd_query.cpp
  cmd_report.cpp
  progress.cpp
  cmd_serve.cpp
  server/bench_server.cpp
  server/json.cpp
  server/protocol.cpp
  server/server.cpp
  server/session.cpp
  cli/cmd_view.cpp
)
set(COSEARCH_SCENARIO_DEPS des mission radio analysis learning)

cosearch_add_module(NAME scenarios
  SOURCES ${COSEARCH_SCENARIO_SOURCES}
  DEPS ${COSEARCH_SCENARIO_DEPS}
  LIBS Boost::program_options Threads::Threads)

# The view room (scenarios/view): its own target over the scenario reader and analysis. Until
# the top floor's rooms split cosearch_scenarios, the view and the CLI that starts it depend on
# each other (static libraries may).
set(COSEARCH_VIEW_DEPS scenarios analysis)
add_subdirectory(view)
target_link_libraries(cosearch_scenarios PRIVATE cosearch::view)

# `bench des --ns3`: the hold model on ns-3's schedulers, when CMake found ns-3
# (COSEARCH_NS3, cmake/CosearchNs3.cmake); without it, --ns3 says what to install.
if(COSEARCH_HAVE_NS3)
  target_sources(cosearch_scenarios PRIVATE bench_des_ns3.cpp)
  target_link_libraries(cosearch_scenarios PRIVATE cosearch::ns3_core)
  target_compile_definitions(cosearch_scenarios PRIVATE COSEARCH_HAVE_NS3=1)
endif()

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
target_sources(cosearch_scenarios PRIVATE ${revision_cpp})
add_dependencies(cosearch_scenarios cosearch_git_revision)

add_executable(cosearch main.cpp)
target_link_libraries(cosearch PRIVATE cosearch::scenarios cosearch_warnings)
target_compile_definitions(cosearch PRIVATE COSEARCH_VERSION="${PROJECT_VERSION}")

# `cosearch report` runs the source tree's analysis/report.py (Python + matplotlib).
set_source_files_properties(cmd_report.cpp PROPERTIES COMPILE_DEFINITIONS
  COSEARCH_REPORT_SCRIPT="${PROJECT_SOURCE_DIR}/analysis/report.py")
