cmake_minimum_required(VERSION 3.25)
project(cosearch VERSION 0.1.0 LANGUAGES CXX)

# cosearch: discrete-event co-simulator for multi-UAV search under jamming.
# One library per top-level folder, layered (see STYLE.md / README "Layout"):
#   des <- radio, mission ; learning (Eigen only) ; analysis <- des, learning ;
#   scenarios <- everything (composition root and the `cosearch` CLI).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(COSEARCH_WERROR "Treat warnings as errors (on in CI)" OFF)
option(COSEARCH_NATIVE "Optimise for this machine's CPU (-march=native); OFF for portable binaries" ON)
option(COSEARCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(COSEARCH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(COSEARCH_FUZZ "Build libFuzzer targets (needs clang)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(CosearchHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(fmt REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
include(CosearchNs3)  # optional ns-3 for `bench des --ns3`: COSEARCH_NS3=AUTO|ON|OFF
include(CosearchMpi)  # optional MPI for `mpirun -np N cosearch sweep|study`: COSEARCH_MPI=AUTO|ON|OFF

add_subdirectory(core)
add_subdirectory(des)
add_subdirectory(radio)
add_subdirectory(mission)
add_subdirectory(learning)
add_subdirectory(analysis)
add_subdirectory(scenarios)

if(COSEARCH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
