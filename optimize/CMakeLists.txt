# optimize/: the identifier (Ceres fit of the motor/ESC model to logged steps), the tuner (NLopt) and the
# post-tune check of its result.
# Depends on cost/ and core/ (plus Ceres, linked here only and kept out of the public headers).
# The identifier uses only its own header-only motor residuals, so it links quadtune_core alone.
find_package(Ceres 2.1 REQUIRED)

# motor_identification.cpp is the only translation unit that includes Ceres (slow to compile).
add_library(quadtune_optimize STATIC motor_steps.cpp motor_identification.cpp motor_identification_report.cpp vehicle_identification.cpp
                                     vehicle_airframe.cpp)
target_include_directories(quadtune_optimize PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quadtune_optimize PUBLIC quadtune_core PRIVATE Ceres::ceres)
quadtune_warnings(quadtune_optimize)

# The tuner: NLopt from libnlopt-cxx-dev, its header and library found directly (Debian's CMake config
# for the C package shadows the C++ one). Only tuner.cpp includes nlopt.hpp; tuned_check.cpp, the
# post-tune check, uses the objective alone.
find_path(NLOPT_INCLUDE_DIR nlopt.hpp REQUIRED)
find_library(NLOPT_CXX_LIBRARY nlopt_cxx REQUIRED)
add_library(quadtune_tuner STATIC tuner.cpp tuned_check.cpp validation.cpp validation_wire.cpp dispersions.cpp)
target_include_directories(quadtune_tuner SYSTEM PRIVATE ${NLOPT_INCLUDE_DIR})
target_link_libraries(quadtune_tuner PUBLIC quadtune_cost PRIVATE ${NLOPT_CXX_LIBRARY})
quadtune_warnings(quadtune_tuner)
