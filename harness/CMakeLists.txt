gear_add_library(harness DEPS gear::physics nlohmann_json::nlohmann_json OpenSSL::Crypto)
