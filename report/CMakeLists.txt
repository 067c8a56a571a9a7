# report/: what the commands show — tables, CSV and JSON of figures, and plots through gnuplot — for
# simulate, tune and compare. Depends on study/, io/ and below.
add_library(quadtune_report STATIC simulate_report.cpp plot.cpp tune_report.cpp compare_tables.cpp compare_plots.cpp
                                   step_plots.cpp
                                   compare_report.cpp)
target_link_libraries(quadtune_report PUBLIC quadtune_study quadtune_io)
quadtune_text_warnings(quadtune_report)
