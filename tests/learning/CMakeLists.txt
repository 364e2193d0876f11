cosearch_add_test(learning layers)
cosearch_add_test(learning net)
cosearch_add_test(learning categorical)
cosearch_add_test(learning optim)
cosearch_add_test(learning gae)
cosearch_add_test(learning trace_store)
cosearch_add_test(learning ppo)
# Slow (>= 5 s each here): the trainer solving the matrix and two-step games, the PPO
# navigation run, the GEMM kernel against the double loop on random shapes.
cosearch_add_test(learning trainer
  SLOW "Trainer.MappoAndIppoFindTheMatrixGameOptimum:Trainer.QmixSolvesTheTwoStepGameWhereIqlSettlesForSeven")
cosearch_add_test(learning ppo_loss)
cosearch_add_test(learning mixer)
cosearch_add_test(learning gemm SLOW "Gemm.MatchesADoubleLoopOnRandomShapesAndEpilogues")
cosearch_add_test(learning navigation SLOW "Navigation.*")
cosearch_add_test(learning replay)
cosearch_add_test(learning qmix LIBS cosearch_test_allocation_counter)
cosearch_add_test(learning rng)
cosearch_add_test(learning policy)
