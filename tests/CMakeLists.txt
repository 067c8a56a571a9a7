# tests/: one GoogleTest executable built from every tests/**/*.cpp. It mirrors the source tree
# (tests/core for core/, tests/io for io/, tests/app for app/, ...) and links whichever project
# libraries exist, so new test folders need no change here.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB_RECURSE QUADTUNE_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
# tests/fuzz/ holds fuzz targets (each with its own entry point), built by its own CMakeLists.txt.
list(FILTER QUADTUNE_TEST_SOURCES EXCLUDE REGEX "/tests/fuzz/")
add_executable(quadtune_tests ${QUADTUNE_TEST_SOURCES})
target_link_libraries(quadtune_tests PRIVATE quadtune_core GTest::gtest_main)
if(TARGET quadtune_cost)
  target_link_libraries(quadtune_tests PRIVATE quadtune_cost)
endif()
if(TARGET quadtune_tuner)
  target_link_libraries(quadtune_tests PRIVATE quadtune_tuner)
endif()
if(TARGET quadtune_optimize)
  target_link_libraries(quadtune_tests PRIVATE quadtune_optimize)
endif()
if(TARGET quadtune_app)
  target_link_libraries(quadtune_tests PRIVATE quadtune_app)
endif()
target_include_directories(quadtune_tests PRIVATE "${PROJECT_SOURCE_DIR}")
# Reference data beside the checkout (tests that need it skip when it is absent; see test_data.hpp).
target_compile_definitions(quadtune_tests PRIVATE QUADTUNE_SHARED_DIR="${QUADTUNE_SHARED_DIR}"
                                                  QUADTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
quadtune_text_warnings(quadtune_tests)
# libpng reads the screenshot of the browser tests (tests/report/browser.hpp); without it they skip.
find_package(PNG QUIET)
if(PNG_FOUND)
  target_link_libraries(quadtune_tests PRIVATE PNG::PNG)
  target_compile_definitions(quadtune_tests PRIVATE QUADTUNE_HAVE_PNG=1)
else()
  target_compile_definitions(quadtune_tests PRIVATE QUADTUNE_HAVE_PNG=0)
endif()

gtest_discover_tests(quadtune_tests DISCOVERY_TIMEOUT 60)

# The DCLIPID C99 reference implementation (firmware/dclipid), compiled as C99 for tests/firmware.
include(${PROJECT_SOURCE_DIR}/firmware/dclipid/dclipid.cmake)
target_link_libraries(quadtune_tests PRIVATE quadtune_dclipid_c)

# Fault injection (tests/faults): kill -9 at random moments of a tune and --resume (5 trials here; run
# the script alone for its default 100), and a full disk during a tune.
if(TARGET quadtune)
  add_test(NAME Faults.Kill9ThenResumeGivesTheUninterruptedResult
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/faults/kill9_resume.sh 5 1 $<TARGET_FILE:quadtune>)
  add_test(NAME Faults.DiskFullIsOneLineNoOutputAndResumable
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/faults/disk_full.sh $<TARGET_FILE:quadtune>)
endif()

# The fuzz targets: libFuzzer binaries with QUADTUNE_FUZZ, else their regression corpus replayed in ctest.
add_subdirectory(fuzz)

# tests/app/validate_mpi_test.cpp and tune_mpi_test.cpp run the built quadtune under mpirun (skipped
# without MPI or mpirun) through tests/app/mpirun_test_util.cpp; the definitions are on that one file, so
# that a change of MPI rebuilds it alone.
if(TARGET quadtune)
  add_dependencies(quadtune_tests quadtune)
  if(QUADTUNE_HAVE_MPI)
    set(QUADTUNE_TEST_HAVE_MPI 1)
  else()
    set(QUADTUNE_TEST_HAVE_MPI 0)
  endif()
  set_source_files_properties(app/mpirun_test_util.cpp PROPERTIES COMPILE_DEFINITIONS
    "QUADTUNE_BINARY=\"$<TARGET_FILE:quadtune>\";QUADTUNE_MPIEXEC=\"${MPIEXEC_EXECUTABLE}\";QUADTUNE_HAVE_MPI=${QUADTUNE_TEST_HAVE_MPI}")
endif()
