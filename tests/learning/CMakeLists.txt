cosearch_add_test(learning layers)
cosearch_add_test(learning net)
cosearch_add_test(learning categorical)
cosearch_add_test(learning optim)
