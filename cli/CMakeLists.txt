file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gear ${srcs} ${GEAR_GIT_REV_CPP})
add_dependencies(gear gear_git_rev)
target_link_libraries(gear PRIVATE gear::physics gear::harness gear::metrics gear::policies
  gear::reports gear::deploy gear::comm CLI11::CLI11)
set_target_properties(gear PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
