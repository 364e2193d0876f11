# `mpirun -np 3 cosearch sweep|study` (scenarios/cluster, docs/CLUSTER.md): the same database
# as one process, row for row; a worker rank killed mid-sweep loses only its run in hand.
# Built when MPI is (COSEARCH_MPI); CI runs them (.ci/run: ctest -L mpi).
if(COSEARCH_HAVE_MPI)
  foreach(script cli_mpi cli_mpi_killed)
    add_test(NAME ${script} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh
      $<TARGET_FILE:cosearch> ${PROJECT_SOURCE_DIR} ${COSEARCH_MPIRUN})
    set_tests_properties(${script} PROPERTIES LABELS "mpi;slow" TIMEOUT 900 RUN_SERIAL TRUE)
  endforeach()
endif()
