# io/: the file formats — YAML configs (airframe, gains, problem), trajectory and motor-log CSV, the
# tune checkpoint and run manifest, JSON, atomic output files, one-line input errors — and, in
# io/logs/, the flight-log readers. Parses and writes; prints nothing (callers print what it returns).
# Depends on optimize/, cost/, core/ plus yaml-cpp (linked here only).
add_subdirectory(logs)

add_library(quadtune_io STATIC
  input_error.cpp line_reader.cpp number_text.cpp utf8.cpp yaml_reader.cpp yaml_writing.cpp output_file.cpp json_writer.cpp config_paths.cpp
  sha256.cpp airframe_file.cpp gains_file.cpp problem_file.cpp trajectory_csv.cpp motor_log.cpp checkpoint.cpp
  manifest.cpp log_airframe.cpp log_series.cpp log_motors.cpp log_vehicle.cpp)
target_include_directories(quadtune_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quadtune_io PUBLIC quadtune_logs quadtune_optimize quadtune_tuner quadtune_cost quadtune_core
                                  PRIVATE yaml-cpp)
# What tune's run manifest records of the program (git describe as of the last configure).
find_package(Git QUIET)
set(QUADTUNE_GIT_DESCRIBE "")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE QUADTUNE_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
set_source_files_properties(manifest.cpp PROPERTIES COMPILE_DEFINITIONS
  "QUADTUNE_VERSION=\"${PROJECT_VERSION}\";QUADTUNE_GIT_DESCRIBE=\"${QUADTUNE_GIT_DESCRIBE}\";QUADTUNE_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")
# The source tree's configs: the last resort after $QUADTUNE_CONFIG_DIR and an installed
# share/quadtune/configs beside the executable (io/config_paths.hpp).
target_compile_definitions(quadtune_io PRIVATE QUADTUNE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
quadtune_text_warnings(quadtune_io)
