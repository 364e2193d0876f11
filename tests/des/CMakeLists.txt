cosearch_add_test(des time)
cosearch_add_test(des kernel)
cosearch_add_test(des periodic)
cosearch_add_test(des random)
