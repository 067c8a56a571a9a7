# app/: the commands of `quadtune` (simulate, tune, compare, identify, export, log, init, validate, analyze): options, exit codes,
# progress and what is printed. Everything else is a library below it. Boost.Program_options is linked
# here only.
add_library(quadtune_app STATIC cli.cpp command_line.cpp simulate_command.cpp tune_command.cpp compare_command.cpp
                                identify_command.cpp identify_vehicle_command.cpp export_command.cpp log_command.cpp
                                init_command.cpp validate_command.cpp analyze_command.cpp progress_line.cpp mpi_job.cpp
                                rank_status.cpp)
target_include_directories(quadtune_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quadtune_app PUBLIC quadtune_report quadtune_firmware quadtune_study quadtune_io
                                   PRIVATE Boost::program_options)
quadtune_text_warnings(quadtune_app)
# MPI for app/mpi_job.cpp alone (root CMakeLists.txt, QUADTUNE_MPI): the one unit that includes mpi.h.
if(QUADTUNE_HAVE_MPI)
  target_link_libraries(quadtune_app PRIVATE MPI::MPI_C)
  set_source_files_properties(mpi_job.cpp PROPERTIES COMPILE_DEFINITIONS QUADTUNE_HAVE_MPI=1)
else()
  set_source_files_properties(mpi_job.cpp PROPERTIES COMPILE_DEFINITIONS QUADTUNE_HAVE_MPI=0)
endif()

add_executable(quadtune main.cpp)
target_link_libraries(quadtune PRIVATE quadtune_app)
set_target_properties(quadtune PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
quadtune_warnings(quadtune)
# bin/ beside share/quadtune/configs: the layout io/config_paths.cpp looks for (root CMakeLists.txt).
install(TARGETS quadtune RUNTIME DESTINATION bin)
