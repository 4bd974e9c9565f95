gear_add_library(metrics DEPS gear::harness)
