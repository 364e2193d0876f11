cosearch_add_test(radio units)
cosearch_add_test(radio channel_model)
cosearch_add_test(radio config)
