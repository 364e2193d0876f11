cosearch_add_test(scenarios/world world)
