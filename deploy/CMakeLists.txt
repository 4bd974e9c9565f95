gear_add_library(deploy DEPS gear::policies gear::harness ${CMAKE_DL_LIBS})
