# cost/: scenarios, metrics, running and measuring a scenario, the objective. Depends on analysis/ (the
# margin limits) and core/; reads no files, prints nothing.
add_library(quadtune_cost STATIC scenario.cpp metrics.cpp run.cpp problem.cpp objective.cpp run_lanes.cpp
                             step_response.cpp)
find_package(Threads REQUIRED)
target_link_libraries(quadtune_cost PUBLIC quadtune_analysis quadtune_core Threads::Threads)
quadtune_warnings(quadtune_cost)
