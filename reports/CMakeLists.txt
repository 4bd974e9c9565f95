gear_add_library(reports DEPS gear::metrics gear::harness ${OpenCV_LIBS} OpenGL::EGL OpenGL::GL)
target_include_directories(gear_reports PRIVATE ${OpenCV_INCLUDE_DIRS})
