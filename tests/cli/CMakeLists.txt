# end-to-end tests run build/gear as a person would
gear_add_tests(cli NEEDS_GEAR DEPS nlohmann_json::nlohmann_json)
if(GEAR_MPI)
  target_compile_definitions(cli_mpi_test PRIVATE GEAR_TEST_MPI)
endif()
