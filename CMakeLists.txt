cmake_minimum_required(VERSION 3.25)
project(talus VERSION 0.1.0 LANGUAGES C CXX)

# Release unless told otherwise: the RVE kernel is the product's engine.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Portable x86-64 by default. TALUS_NATIVE=ON builds for this machine's CPU
# (-march=native: AVX2/AVX-512 and FMA where present). FMA contraction changes
# results at round-off, and the binary may not run on an older CPU: measured
# gain in docs/benchmarks.md.
option(TALUS_NATIVE "Build for the host CPU (-march=native)" OFF)
if(TALUS_NATIVE)
  add_compile_options(-march=native)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TalusWarnings)
include(TalusSanitizers)
include(TalusDependencies)

enable_testing()

add_subdirectory(text)
add_subdirectory(scene)
add_subdirectory(hdf5)
add_subdirectory(dem)
add_subdirectory(mpm)
add_subdirectory(coupling)
add_subdirectory(app)
add_subdirectory(tests)
# Programs that print figures, never tests: the sanitized CI build leaves them out.
option(TALUS_BENCHMARKS "Build the benchmarks (bench/)" ON)
if(TALUS_BENCHMARKS)
  add_subdirectory(bench)
endif()
