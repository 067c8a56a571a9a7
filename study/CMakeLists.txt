# study/: the paper's experiments (Zhang et al., 2024: step, sine, waypoint, wind hover; the wind
# calibration), its reported numbers as data, the claims checked against simulated results, and tuning
# each controller on them. Depends on io/ (JSON), optimize/, cost/, analysis/ and core/; no printing
# but the claims' own table.
add_library(quadtune_study STATIC paper_numbers.cpp experiments.cpp claims.cpp tune_controllers.cpp)
target_link_libraries(quadtune_study PUBLIC quadtune_io quadtune_tuner quadtune_cost quadtune_analysis quadtune_core)
quadtune_text_warnings(quadtune_study)
