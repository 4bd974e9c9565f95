gear_add_tests(physics DEPS gear::physics)
