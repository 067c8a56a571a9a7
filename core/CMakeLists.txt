# core/: plant, motors, mixer, controllers, simulator. Depends on Eigen only; reads no files, prints nothing.
add_library(quadtune_core STATIC
  airframe.cpp mixer.cpp plant.cpp lane_isa.cpp plant_lanes.cpp control_common.cpp pid.cpp velocity_loop.cpp
  cascade_controller.cpp cascade_paper_form.cpp cascade_px4_form.cpp cascade_ardupilot_form.cpp cascade_lanes.cpp
  hsic.cpp dclipid_controller.cpp pid_controller.cpp simulator.cpp wind.cpp
  environment.cpp px4_form_controller.cpp ardupilot_form_controller.cpp controller_family.cpp)
target_include_directories(quadtune_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quadtune_core PUBLIC Eigen3::Eigen)
quadtune_warnings(quadtune_core)
# The lane (SIMD) code must give the scalar code's bits in every lane: no fused multiply-adds; no errno
# from sqrt and no trapping floating-point exceptions, so that sqrt and the selects of computed values
# vectorise (none of the three changes a value: tests/core/*_lanes_test.cpp compare bits).
set_source_files_properties(plant_lanes.cpp cascade_lanes.cpp PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
