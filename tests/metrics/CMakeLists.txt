gear_add_tests(metrics DEPS gear::metrics)
