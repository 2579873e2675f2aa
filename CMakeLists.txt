cmake_minimum_required(VERSION 3.25)
project(svolod VERSION 0.1.0 LANGUAGES C CXX
  DESCRIPTION "Level-of-detail sparse voxel octrees for production path tracing")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# What to build. The sanitizer and fuzz builds only need the format library and its tests, so
# they skip everything heavier (the baker and renderer pull in Embree, OpenSubdiv, OIIO).
option(SVOLOD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SVOLOD_FORMAT_ONLY "Build only format/ and its tests (sanitizer and fuzz builds)" OFF)
option(SVOLOD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(SVOLOD_BUILD_TESTS "Build the test suite" ON)
option(SVOLOD_BUILD_BENCHMARKS "Build the benchmarks" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SvolodWarnings)
include(GNUInstallDirs)  # the libraries' install include directory (cmake/SvolodInstall.cmake)

if(SVOLOD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SVOLOD_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  set(SVOLOD_FORMAT_ONLY ON CACHE BOOL "" FORCE)
  set(SVOLOD_SANITIZE ON CACHE BOOL "" FORCE)
  add_compile_options(-fsanitize=fuzzer-no-link)
  # Checksums accept anything in this build only (format/src/checksum.h).
  add_compile_definitions(FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)
endif()
if(SVOLOD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Found here so that every directory sees the imported target.
find_package(XXHash REQUIRED)

add_subdirectory(math)
add_subdirectory(format)
if(SVOLOD_FUZZ)
  add_subdirectory(baker)  # the importers' fuzz targets (tests/fuzz)
elseif(NOT SVOLOD_FORMAT_ONLY)
  add_subdirectory(baker)
  add_subdirectory(runtime)
  add_subdirectory(scene)
  add_subdirectory(farm)
  add_subdirectory(tools)
  add_subdirectory(pipeline_examples)
endif()

if(NOT SVOLOD_FUZZ)
  include(SvolodInstall)
endif()

if(SVOLOD_BUILD_TESTS OR SVOLOD_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()
