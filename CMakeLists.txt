cmake_minimum_required(VERSION 3.20)
project(quadtune VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(QUADTUNE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(QUADTUNE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(QUADTUNE_BUILD_BENCH "Build the Google Benchmark suite" ON)
# tests/fuzz/FUZZING.md: with clang, the readers' fuzz targets as libFuzzer binaries (ASan + UBSan, every
# library instrumented for coverage); off, the same targets replay their regression corpus in ctest.
option(QUADTUNE_FUZZ "Build tests/fuzz as libFuzzer binaries (clang only)" OFF)

# Warnings are errors for the project's own code only (targets call quadtune_warnings()).
function(quadtune_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion -Werror)
  # The gate is g++'s warnings; clang's extra ones in a fuzzing build are not to stop it.
  if(QUADTUNE_FUZZ)
    target_compile_options(${target} PRIVATE -Wno-error)
  endif()
endfunction()

# GCC 12 reports a false -Wrestrict inside std::string's operator+("literal", string) at -O2
# (GCC bug 105651); the text-building code above cost/ is full of that idiom.
function(quadtune_text_warnings target)
  quadtune_warnings(${target})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
endfunction()

if(QUADTUNE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # Eigen stops trusting malloc's 16-byte alignment when it sees __SANITIZE_ADDRESS__ and then pads
  # each block itself; Debian's Ceres (not built with ASan) frees Eigen blocks with plain free(). With
  # both kinds of inline Eigen code in one binary, a block padded by ours was freed by Ceres's (bad-free
  # in CovarianceImpl's BDCSVD). glibc's and ASan's malloc are both 16-byte aligned on x86-64, so tell
  # our Eigen what Ceres's Eigen already assumes.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

if(QUADTUNE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "QUADTUNE_FUZZ needs clang (libFuzzer), found ${CMAKE_CXX_COMPILER_ID}: "
                        "configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  # Every library gets libFuzzer's coverage instrumentation; only the targets link its main
  # (tests/fuzz/CMakeLists.txt). Same Eigen alignment rule as QUADTUNE_SANITIZE above.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Boost REQUIRED COMPONENTS program_options)

# MPI (Debian's OpenMPI: libopenmpi-dev, openmpi-bin) lets `mpirun -np K quadtune validate` share the
# cases out over K processes (docs/validation.md §5). AUTO: with MPI where it is found, without it
# otherwise; ON: MPI is required; OFF: never. Only app/mpi_job.cpp includes mpi.h; only the app links it.
set(QUADTUNE_MPI AUTO CACHE STRING "Build with MPI: AUTO (where found), ON (required) or OFF")
set_property(CACHE QUADTUNE_MPI PROPERTY STRINGS AUTO ON OFF)
set(QUADTUNE_HAVE_MPI OFF)
if(QUADTUNE_MPI STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS C)
elseif(NOT QUADTUNE_MPI STREQUAL "OFF")
  find_package(MPI QUIET COMPONENTS C)
endif()
if(MPI_C_FOUND AND NOT QUADTUNE_MPI STREQUAL "OFF")
  set(QUADTUNE_HAVE_MPI ON)
endif()
message(STATUS "quadtune: MPI ${QUADTUNE_HAVE_MPI} (QUADTUNE_MPI=${QUADTUNE_MPI})")

# Where the shared reference data lives (../shared beside the checkout); tests skip when it is absent.
set(QUADTUNE_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH "Path to the shared/ folder")

# The layers, each knowing only those before it (docs/architecture.md "Folders"; checked by
# tests/layout_test.cpp):
#   core → analysis → cost → optimize → io → firmware, study → report → app
add_subdirectory(core)
add_subdirectory(analysis)
add_subdirectory(cost)
add_subdirectory(optimize)
add_subdirectory(io)
add_subdirectory(firmware)
add_subdirectory(study)
add_subdirectory(report)
add_subdirectory(app)

# `cmake --install build --prefix P`: P/bin/quadtune (app/CMakeLists.txt) and the bundled configs in
# P/share/quadtune/configs, where the installed executable looks for them relative to itself
# (io/config_paths.hpp), so P can be moved. Tests and benchmarks are not installed.
install(DIRECTORY configs/airframes configs/gains configs/problems DESTINATION share/quadtune/configs)

if(QUADTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QUADTUNE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(QUADTUNE_BUILD_TESTS)
  # Installs this build into a scratch prefix, moves the prefix and runs the moved quadtune (needs the
  # quadtune target built).
  add_test(NAME install_relocatable
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSCRATCH_DIR=${CMAKE_BINARY_DIR}/install_test
                   -DCONFIG=$<CONFIG> -P ${PROJECT_SOURCE_DIR}/tests/install_relocatable.cmake)
  set_tests_properties(install_relocatable PROPERTIES TIMEOUT 120)
endif()
