# io/logs/: flight-log readers (PX4 ULog, ArduPilot DataFlash, Betaflight blackbox CSV, PX4 parameter
# scripts), each from its format's own documentation. Standard library only; no printing.
add_library(quadtune_logs STATIC flight_log.cpp ulog.cpp dataflash.cpp blackbox_csv.cpp param_script.cpp log_file.cpp)
target_include_directories(quadtune_logs PUBLIC ${PROJECT_SOURCE_DIR})
quadtune_warnings(quadtune_logs)
