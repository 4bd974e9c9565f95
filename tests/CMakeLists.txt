# tests mirror the source tree: tests/<folder>/<file>_test.cpp tests <folder>/<file>.cpp
add_subdirectory(comm)
add_subdirectory(physics)
add_subdirectory(harness)
add_subdirectory(metrics)
add_subdirectory(policies)
add_subdirectory(reports)
add_subdirectory(deploy)
add_subdirectory(cli)
