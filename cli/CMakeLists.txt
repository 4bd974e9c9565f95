file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gear ${srcs})
target_link_libraries(gear PRIVATE gear::physics gear::harness gear::metrics gear::policies
  gear::reports CLI11::CLI11)
target_compile_definitions(gear PRIVATE GEAR_GIT_REV="${GEAR_GIT_REV}")
set_target_properties(gear PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
