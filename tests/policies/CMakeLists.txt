gear_add_tests(policies DEPS gear::policies)
