gear_add_library(physics DEPS Eigen3::Eigen Threads::Threads ${BULLET_LIBRARIES})
target_include_directories(gear_physics PRIVATE ${BULLET_INCLUDE_DIRS})
target_compile_definitions(gear_physics PRIVATE ${BULLET_DEFINITIONS})
