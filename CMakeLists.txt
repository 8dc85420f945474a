cmake_minimum_required(VERSION 3.24)
project(gaitopt VERSION 0.1.0 LANGUAGES C CXX)

# C++ core of gaitopt: HZD gait optimization on Pinocchio (templated on casadi::SX),
# CasADi and Ipopt. Every C++ dependency comes from PyPI wheels found at configure time
# (see cmake/WheelPrefixes.cmake): `pin` (Pinocchio under cmeel.prefix) and `casadi`.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GAITOPT_BUILD_TESTS "Build the C++ unit tests (ctest)" ON)
option(GAITOPT_BUILD_PYTHON "Build the pybind11 module" ON)
option(GAITOPT_WARNINGS_AS_ERRORS "Treat warnings in our sources as errors" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(WheelPrefixes)
gaitopt_find_wheel_prefixes()

find_package(pinocchio 4 REQUIRED)
find_package(casadi 3.6 REQUIRED)

# Warnings for our own targets (third-party headers are included as SYSTEM).
add_library(gaitopt_warnings INTERFACE)
target_compile_options(gaitopt_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>
  $<$<AND:$<CXX_COMPILER_ID:GNU,Clang>,$<BOOL:${GAITOPT_WARNINGS_AS_ERRORS}>>:-Werror>)

add_subdirectory(cpp/hzd)

if(GAITOPT_BUILD_PYTHON)
  add_subdirectory(cpp/bindings)
  # Ship the bundled robots inside the package for non-editable installs (pip install .).
  install(DIRECTORY robots/ DESTINATION gaitopt/robots)
endif()

if(GAITOPT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
