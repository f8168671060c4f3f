# facet — compress measured spectral BRDFs into a factored microfacet model and render
# measured vs compressed side by side (see README.md and DESIGN notes in each layer).
cmake_minimum_required(VERSION 3.20)
project(facet LANGUAGES CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FACET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FACET_BUILD_TESTS "Build the Catch2 tests" ON)
option(FACET_BUILD_BENCH "Build the benchmarks" ON)
option(FACET_FUZZ "Build only the libFuzzer targets of fuzz/ (clang; ASan + UBSan)" OFF)
# The Python module (python/): not in sanitizer builds, whose runtime a python3 process lacks.
option(FACET_BUILD_PYTHON "Build the facet Python module (pybind11)" ON)
if(FACET_SANITIZE)
  set(FACET_BUILD_PYTHON OFF)
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(FACET_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(FACET_FUZZ)
  # A build folder of its own (scripts/fuzz.sh): the parsers' libraries instrumented for
  # coverage and sanitizers, and the fuzz targets; no tests, benchmarks or app.
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FACET_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(FACET_BUILD_TESTS OFF)
  set(FACET_BUILD_BENCH OFF)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/Dependencies.cmake)

# Layers, lowest first; each folder is one library and only links the ones below it.
add_subdirectory(brdf)
add_subdirectory(compress)
if(FACET_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()
add_subdirectory(renderer)
add_subdirectory(analysis)
add_subdirectory(app)

if(FACET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FACET_BUILD_PYTHON)
  add_subdirectory(python)  # after enable_testing(): its pytest files register as ctest tests
endif()
if(FACET_BUILD_BENCH)
  add_subdirectory(bench)
  add_subdirectory(tools)
endif()
