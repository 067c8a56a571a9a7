# cost/: scenarios, metrics, running and measuring a scenario. Depends on core/ only.
add_library(quadtune_cost STATIC scenario.cpp metrics.cpp run.cpp problem.cpp objective.cpp margins.cpp run_lanes.cpp)
find_package(Threads REQUIRED)
target_link_libraries(quadtune_cost PUBLIC quadtune_core Threads::Threads)
quadtune_warnings(quadtune_cost)
