# report/: what the commands show — tables, CSV and JSON of figures, plots through gnuplot, and the
# self-contained report.html — for the commands. Depends on study/, io/ and below.
add_library(quadtune_report STATIC simulate_report.cpp plot.cpp tune_report.cpp compare_tables.cpp compare_plots.cpp
                                   compare_report.cpp frequency_plots.cpp html_report.cpp html_pages.cpp validation_plots.cpp
                                   step_plots.cpp)
target_link_libraries(quadtune_report PUBLIC quadtune_study quadtune_io)
quadtune_text_warnings(quadtune_report)
