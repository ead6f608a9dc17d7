cmake_minimum_required(VERSION 3.20)
project(demcal VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DEMCAL_WERROR "Treat warnings as errors" OFF)
option(DEMCAL_NATIVE "Tune for the build machine (-march=native)" OFF)
option(DEMCAL_BUILD_TESTS "Build the GoogleTest suite" ON)
# A team's step phases timed per thread, the running averages printed to stderr every 20,000
# steps (bench/team_phases.sh); off in every other build: two clock reads per phase.
option(DEMCAL_PHASE_TIMES "Time a team's step phases per thread" OFF)
if(DEMCAL_PHASE_TIMES)
  add_compile_definitions(DEMCAL_PHASE_TIMES=1)
endif()

include(cmake/deps.cmake)
include(cmake/warnings.cmake)
include(cmake/compile_time.cmake)

# Determinism: no fused multiply-add contraction, so the same source gives the same bits
# whatever the optimiser decides (see docs/architecture.md, "Determinism").
add_compile_options(-ffp-contract=off)
if(DEMCAL_NATIVE)
  add_compile_options(-march=native)
endif()

add_subdirectory(dem)
add_subdirectory(calibrate)
add_subdirectory(server)

if(DEMCAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
