# tests/fuzz/: one fuzz target per reader (FUZZING.md). QUADTUNE_FUZZ=ON (clang): fuzz_<target> libFuzzer
# binaries, all built by the target `quadtune_fuzz`. Otherwise: quadtune_fuzz_replay (every target in one
# translation unit, replay_main.cpp) and one ctest per target replaying its seeds (seed_sources.txt) and
# its regression inputs (regressions/<target>/), so that every input that ever misbehaved stays a test.
set(QUADTUNE_FUZZ_TARGETS airframe_file gains_file problem_file motor_log trajectory_csv checkpoint px4_file
    ardupilot_file betaflight_file c_file param_script ulog dataflash blackbox_csv log_file log_vehicle)

if(QUADTUNE_FUZZ)
  add_custom_target(quadtune_fuzz)
  foreach(name IN LISTS QUADTUNE_FUZZ_TARGETS)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE quadtune_firmware quadtune_io quadtune_logs)
    target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(fuzz_${name} PRIVATE QUADTUNE_FUZZ_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(quadtune_fuzz fuzz_${name})
  endforeach()
  return()
endif()

add_executable(quadtune_fuzz_replay replay_main.cpp)
target_link_libraries(quadtune_fuzz_replay PRIVATE quadtune_firmware quadtune_io quadtune_logs)
target_include_directories(quadtune_fuzz_replay PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(quadtune_fuzz_replay PRIVATE QUADTUNE_FUZZ_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
quadtune_text_warnings(quadtune_fuzz_replay)

# A new regression input (or target folder) re-runs this at the next build.
file(GLOB_RECURSE regression_inputs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/regressions/*")
# seed_sources.txt: "<target> <path>…" per line, paths relative to the source tree.
file(STRINGS seed_sources.txt seed_lines REGEX "^[a-z]")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS seed_sources.txt)
foreach(line IN LISTS seed_lines)
  string(REGEX REPLACE "[ \t]+" ";" words "${line}")
  list(POP_FRONT words name)
  set(inputs "")
  foreach(relative IN LISTS words)
    if(relative MATCHES "^\\.\\./shared/")
      string(REGEX REPLACE "^\\.\\./shared/" "${QUADTUNE_SHARED_DIR}/" absolute "${relative}")
    else()
      set(absolute "${PROJECT_SOURCE_DIR}/${relative}")
    endif()
    if(EXISTS "${absolute}")
      list(APPEND inputs "${absolute}")
    endif()
  endforeach()
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}")
    list(APPEND inputs "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}")
  endif()
  if(NOT name IN_LIST QUADTUNE_FUZZ_TARGETS)
    message(FATAL_ERROR "tests/fuzz/seed_sources.txt: ${name}: expected one of ${QUADTUNE_FUZZ_TARGETS}")
  endif()
  add_test(NAME fuzz_replay_${name} COMMAND quadtune_fuzz_replay ${name} ${inputs})
  set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 120 ENVIRONMENT "TMPDIR=${CMAKE_CURRENT_BINARY_DIR}")
endforeach()
