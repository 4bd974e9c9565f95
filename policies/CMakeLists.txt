gear_add_library(policies DEPS gear::harness gear::comm nlohmann_json::nlohmann_json)
