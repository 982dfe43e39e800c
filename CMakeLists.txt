cmake_minimum_required(VERSION 3.22)
project(airdrop VERSION 0.1.0 LANGUAGES CXX)

# Options are namespaced AIRDROP_*.
# AIRDROP_NATIVE=OFF builds portable x86-64 programs (deploy/package.sh does,
# for the .deb); ON, the default, is faster on the build machine (README,
# "Portable build").
option(AIRDROP_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
option(AIRDROP_BUILD_TESTS "Build unit and integration tests" ON)
option(AIRDROP_BUILD_BENCHMARKS "Build Google Benchmark programs" ON)
option(AIRDROP_BUILD_SYSTEM_TESTS "Build the fault, security and multi-host test suites" ON)
option(AIRDROP_WITH_DDS "Build the Fast DDS processes (actor, replay, learner, spy)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(cmake/Warnings.cmake)
include(cmake/Sanitizers.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
if(AIRDROP_WITH_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)
endif()

# Everything the project compiles gets these flags through airdrop_options.
# airdrop_arch carries -march: every translation unit that sees Eigen types
# must agree on it (vector alignment is part of Eigen's ABI), so libraries
# that expose Eigen link it PUBLIC.
add_library(airdrop_arch INTERFACE)
if(AIRDROP_NATIVE)
  target_compile_options(airdrop_arch INTERFACE -march=native)
endif()
add_library(airdrop_options INTERFACE)
target_compile_features(airdrop_options INTERFACE cxx_std_20)
# Optimisation for Release and RelWithDebInfo. The sanitizer presets use -O1:
# their builds take half as long and their reports keep exact stacks.
set(AIRDROP_OPTIMIZE "-O3" CACHE STRING "Optimisation flag for Release and RelWithDebInfo builds")
target_compile_options(airdrop_options INTERFACE $<$<CONFIG:Release,RelWithDebInfo>:${AIRDROP_OPTIMIZE}>)
target_link_libraries(airdrop_options INTERFACE airdrop_arch airdrop_warnings airdrop_sanitizers)

if(AIRDROP_BUILD_TESTS OR AIRDROP_BUILD_BENCHMARKS)
  enable_testing()
endif()
if(AIRDROP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(AIRDROP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(common)
add_subdirectory(replay)
add_subdirectory(learner)
add_subdirectory(actor)
if(AIRDROP_WITH_DDS)
  add_subdirectory(idl)
  add_subdirectory(spy)
endif()
add_subdirectory(tests)
include(cmake/Install.cmake)
