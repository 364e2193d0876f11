cosearch_add_test(mission config)
cosearch_add_test(mission grid)
cosearch_add_test(mission sensor)
cosearch_add_test(mission tpm)
