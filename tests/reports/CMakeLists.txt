gear_add_tests(reports DEPS gear::reports)
