gear_add_tests(deploy DEPS gear::deploy gear::harness)
