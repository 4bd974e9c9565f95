gear_add_library(policies DEPS gear::harness nlohmann_json::nlohmann_json)
