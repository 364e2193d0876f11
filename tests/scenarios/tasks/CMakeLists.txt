cosearch_add_test(scenarios/tasks tasks)
cosearch_add_test(scenarios/tasks qmix_spectrum LABELS slow)
