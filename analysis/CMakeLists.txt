# analysis/: loop analysis on the simulator (gain/phase margins and peak sensitivity from a sine-dwell
# loop-break measurement). Depends on core/ only; reads no files, prints nothing.
add_library(quadtune_analysis STATIC margins.cpp)
target_link_libraries(quadtune_analysis PUBLIC quadtune_core)
quadtune_warnings(quadtune_analysis)
