cmake_minimum_required(VERSION 3.18)
project(tempo VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TEMPO_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(TEMPO_BUILD_BENCH "Build the Google Benchmark binaries" ON)
option(TEMPO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The libFuzzer targets of fuzz/ (make fuzz) instead of the tools, tests and benchmarks: clang only, and without
# libtorch (compiled with gcc), so lib/train and everything linking it are left out.
option(TEMPO_FUZZ "Build only the fuzz targets (clang; no libtorch)" OFF)

# Warnings on and kept at zero in tempo's own code.
set(TEMPO_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
    -Wunused -Woverloaded-virtual -Wnull-dereference -Wformat=2)
if(TEMPO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TEMPO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TEMPO_FUZZ needs clang's libFuzzer: configure with CC=clang CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Threads REQUIRED)
# libtorch (Debian's libtorch-dev); only lib/train and the tests of it compile against its headers.
if(NOT TEMPO_FUZZ)
  find_package(Torch REQUIRED)
endif()

# The tempo version and the source directory are compiled in so that outputs record what made them.
set(TEMPO_SOURCE_DIR "${CMAKE_SOURCE_DIR}")
set(TEMPO_DATA_DIR "${CMAKE_SOURCE_DIR}/data")

function(tempo_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR}/lib)
  target_compile_options(${name} PRIVATE ${TEMPO_WARNINGS})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
endfunction()

add_subdirectory(lib)
if(TEMPO_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()
add_subdirectory(apps)

if(TEMPO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(TEMPO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
