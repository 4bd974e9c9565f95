# MPI is optional: GEAR_MPI (ON when Open MPI or another MPI is found) compiles the ranks
# in; without it comm/ is the one-process case and everything runs as before.
gear_add_library(comm)
if(GEAR_MPI)
  target_link_libraries(gear_comm PUBLIC MPI::MPI_CXX)
  target_compile_definitions(gear_comm PRIVATE GEAR_MPI)
endif()
