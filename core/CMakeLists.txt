# core/: plant, motors, mixer, controllers, simulator. Depends on Eigen only; reads no files, prints nothing.
add_library(quadtune_core STATIC
  airframe.cpp mixer.cpp plant.cpp plant_lanes.cpp control_common.cpp pid.cpp velocity_loop.cpp
  cascade_controller.cpp hsic.cpp dclipid_controller.cpp pid_controller.cpp simulator.cpp wind.cpp environment.cpp
  px4_form_controller.cpp ardupilot_form_controller.cpp)
target_include_directories(quadtune_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quadtune_core PUBLIC Eigen3::Eigen)
quadtune_warnings(quadtune_core)
# PlantLanes must give Plant's bits in every lane: no fused multiply-adds; no errno, so that sqrt can
# be vectorised (its values do not change).
set_source_files_properties(plant_lanes.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
