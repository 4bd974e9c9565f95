gear_add_tests(harness DEPS gear::harness)
