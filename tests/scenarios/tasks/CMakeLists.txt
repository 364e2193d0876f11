cosearch_add_test(scenarios/tasks tasks)
