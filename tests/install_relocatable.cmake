# CTest install_relocatable (root CMakeLists.txt): `cmake --install` of the build into a scratch prefix,
# the prefix moved to another folder, then the moved quadtune must name its own share/quadtune/configs
# (io/config_paths.hpp) and fly the default simulation, which loads the bundled airframe and gains.
#   cmake -DBUILD_DIR=<build folder> -DSCRATCH_DIR=<folder to use, emptied first> [-DCONFIG=<config>]
#         -P tests/install_relocatable.cmake
cmake_minimum_required(VERSION 3.20)

foreach(variable BUILD_DIR SCRATCH_DIR)
  if(NOT ${variable})
    message(FATAL_ERROR "install_relocatable.cmake: expected -D${variable}=<folder>, found none")
  endif()
  get_filename_component(${variable} "${${variable}}" ABSOLUTE)  # the commands below run in SCRATCH_DIR
endforeach()

# Runs a command; stops with its output unless it exits 0. Sets <prefix>_output to its standard output.
function(run prefix)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY "${SCRATCH_DIR}" RESULT_VARIABLE code
                  OUTPUT_VARIABLE output ERROR_VARIABLE error)
  if(NOT code STREQUAL "0")
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "${command}: expected exit 0, found ${code}\nstdout:\n${output}\nstderr:\n${error}")
  endif()
  set(${prefix}_output "${output}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${SCRATCH_DIR}")
file(MAKE_DIRECTORY "${SCRATCH_DIR}/elsewhere")
set(prefix "${SCRATCH_DIR}/prefix")
set(moved "${SCRATCH_DIR}/elsewhere/prefix")

set(config_option)
if(CONFIG)
  set(config_option --config "${CONFIG}")
endif()
run(install "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}" ${config_option})
file(RENAME "${prefix}" "${moved}")

# Only the program and the configs: no tests, no benchmarks, no libraries.
file(GLOB_RECURSE installed RELATIVE "${moved}" "${moved}/*")
foreach(file IN LISTS installed)
  if(NOT file STREQUAL "bin/quadtune" AND NOT file MATCHES "^share/quadtune/configs/(airframes|gains|problems)/")
    message(FATAL_ERROR "${moved}/${file}: expected only bin/quadtune and share/quadtune/configs, found this")
  endif()
endforeach()
foreach(file bin/quadtune share/quadtune/configs/airframes/paper_table1.yaml
             share/quadtune/configs/problems/dclipid_paper.yaml)
  if(NOT EXISTS "${moved}/${file}")
    message(FATAL_ERROR "${moved}/${file}: expected after cmake --install, found nothing")
  endif()
endforeach()

# The source tree's configs are still there, so a run that works proves little: --help must name the
# moved configs (/proc/self/exe has its symbolic links resolved, hence the real path).
unset(ENV{QUADTUNE_CONFIG_DIR})
file(REAL_PATH "${moved}/share/quadtune/configs" expected_configs)
run(help "${moved}/bin/quadtune" --help)
string(FIND "${help_output}" "Bundled configs: ${expected_configs} " at)
if(at EQUAL -1)
  message(FATAL_ERROR "quadtune --help: expected 'Bundled configs: ${expected_configs} ', found:\n${help_output}")
endif()

run(simulate "${moved}/bin/quadtune" simulate --json)
string(FIND "${simulate_output}" "/share/quadtune/configs/airframes/paper_table1.yaml\"" at)
if(NOT simulate_output MATCHES "^{" OR at EQUAL -1)
  message(FATAL_ERROR "quadtune simulate --json: expected a JSON object naming the installed "
                      "share/quadtune/configs/airframes/paper_table1.yaml, found:\n${simulate_output}")
endif()

file(REMOVE_RECURSE "${SCRATCH_DIR}")
message(STATUS "installed, moved to ${moved} and run: ok")
