# gear: multi-task drone aerobatics with geometric symmetries (GEAR reproduction).
# One library target per folder (gear::<folder>), one executable (build/gear).
cmake_minimum_required(VERSION 3.25)
project(gear LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(GEAR_BUILD_TESTS "build the GoogleTest suite" ON)
option(GEAR_NATIVE "compile for this machine's instruction set (AVX2/FMA for Eigen GEMM)" ON)

if(GEAR_NATIVE)
  add_compile_options(-march=native)
endif()
# GCC 12 reports false maybe-uninitialized inside Eigen's AVX-512 kernels
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-maybe-uninitialized)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Bullet REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(MPI COMPONENTS CXX)
option(GEAR_MPI "run evaluation across MPI ranks (mpirun -np K gear ...)" ${MPI_CXX_FOUND})
if(GEAR_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "GEAR_MPI=ON but no MPI was found (Debian: libopenmpi-dev)")
endif()

# git revision, recorded in every result file: regenerated at every build
set(GEAR_GIT_REV_CPP ${PROJECT_BINARY_DIR}/git_rev.cpp)
add_custom_target(gear_git_rev
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${GEAR_GIT_REV_CPP}
          -P ${PROJECT_SOURCE_DIR}/cmake/git_rev.cmake
  BYPRODUCTS ${GEAR_GIT_REV_CPP} COMMENT "git revision")

# gear_add_library(<folder> DEPS ...): every .cpp in the folder becomes gear::<folder>
function(gear_add_library name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_library(gear_${name} STATIC ${srcs})
  add_library(gear::${name} ALIAS gear_${name})
  set_target_properties(gear_${name} PROPERTIES LINKER_LANGUAGE CXX)
  target_include_directories(gear_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(gear_${name} PUBLIC ${ARG_DEPS})
endfunction()

add_subdirectory(comm)
add_subdirectory(physics)
add_subdirectory(harness)
add_subdirectory(metrics)
add_subdirectory(policies)
add_subdirectory(reports)
add_subdirectory(deploy)
add_subdirectory(cli)

if(GEAR_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
  # gear_add_tests(<folder> DEPS ...): every tests/<folder>/*_test.cpp is one test binary
  function(gear_add_tests folder)
    cmake_parse_arguments(ARG "NEEDS_GEAR" "" "DEPS" ${ARGN})
    file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
    foreach(src ${tests})
      get_filename_component(stem ${src} NAME_WE)
      set(target ${folder}_${stem})
      add_executable(${target} ${src})
      target_link_libraries(${target} PRIVATE ${ARG_DEPS} GTest::gtest_main)
      target_compile_definitions(${target} PRIVATE
        GEAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GEAR_BINARY_DIR="${PROJECT_BINARY_DIR}")
      if(ARG_NEEDS_GEAR)
        add_dependencies(${target} gear)
      endif()
      gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
        WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    endforeach()
  endfunction()
  add_subdirectory(tests)
endif()
