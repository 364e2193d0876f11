# The command line end to end: views agree with the printed table, runs are reproducible,
# bad input exits 2 and writes nothing, a killed run leaves no partial rows, SIGINT and
# SIGTERM stop every long command the same way, policy names never load files, faults while
# writing exit 2 with earlier runs intact, every --json line is JSON (docs/RELIABILITY.md).
cosearch_add_test(scenarios/cli json_lines)
foreach(script cli_run_views cli_determinism cli_bad_input cli_killed_run cli_sweep cli_train
    cli_json cli_interrupt cli_policy_names cli_faults cli_fast_forward cli_train_view cli_policies)
  add_test(NAME ${script} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh
    $<TARGET_FILE:cosearch> ${PROJECT_SOURCE_DIR})
  set_tests_properties(${script} PROPERTIES LABELS cli)
endforeach()
# Training a few episodes of each task and algorithm takes ~20 s: slow.
set_tests_properties(cli_train PROPERTIES LABELS "cli;slow")
# The shipped policies' playbacks (220 episodes, 20 of them of the paper-scenario search
# policy) and an export of a 20-episode training: about 8 s.
set_tests_properties(cli_policies PROPERTIES LABELS "cli;slow")
# 30 training episodes with the view, then the playback to compare: about 7 s.
set_tests_properties(cli_train_view PROPERTIES LABELS "cli;slow")
# The learned-search regression: 1000 training episodes on the small search scenario, about
# a minute on one idle core (AVX2), then the playback on 100 held-out layouts.
add_test(NAME cli_learn_search COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_learn_search.sh
  $<TARGET_FILE:cosearch> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_learn_search PROPERTIES LABELS "cli;slow" TIMEOUT 600)

# `bench des --ns3`: with ns-3 every ns3_* case and ratio appears; without it, a clear error
# naming libns3-dev and exit 2 (COSEARCH_NS3, cmake/CosearchNs3.cmake).
if(COSEARCH_HAVE_NS3)
  set(cli_bench_ns3_mode ns3)
else()
  set(cli_bench_ns3_mode no-ns3)
endif()
add_test(NAME cli_bench_ns3 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_bench_ns3.sh
  $<TARGET_FILE:cosearch> ${cli_bench_ns3_mode})
set_tests_properties(cli_bench_ns3 PROPERTIES LABELS cli TIMEOUT 30)
