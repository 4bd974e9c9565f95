gear_add_tests(comm DEPS gear::comm)
