# bench/: Google Benchmark timings of the hot path (plant step, closed-loop step, whole scenarios).
# Also the flight-log readers (io/logs/). Depends on everything below app/ and on app/ for the tuner
# benchmarks; nothing depends on it.
find_package(benchmark 1.7 REQUIRED)

if(CMAKE_BUILD_TYPE AND NOT CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
  message(WARNING "quadtune_bench: CMAKE_BUILD_TYPE is ${CMAKE_BUILD_TYPE}; timings are only meaningful "
                  "in a Release build (-DCMAKE_BUILD_TYPE=Release)")
endif()

add_executable(quadtune_bench quadtune_bench.cpp lanes_bench.cpp objective_bench.cpp identify_bench.cpp validate_bench.cpp
                              tune_bench.cpp ulog_bench.cpp dataflash_bench.cpp blackbox_csv_bench.cpp)
target_link_libraries(quadtune_bench PRIVATE quadtune_core quadtune_cost benchmark::benchmark quadtune_optimize quadtune_app)
target_include_directories(quadtune_bench PRIVATE "${PROJECT_SOURCE_DIR}")
quadtune_warnings(quadtune_bench)
