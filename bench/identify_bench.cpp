// Motor identification timings: the SO_V5 thrust-stand log (../shared/data/motor-logs, 8409 rows, 27
// steps; goal < 100 ms for the fit) and a synthetic 100 000-sample log from the project's plant.
// The shared folder is found beside the checkout (from this file's path) or through the environment
// variable QUADTUNE_SHARED_DIR; without it the SO_V5 benchmarks report an error and the others run.
#include <cstdlib>
#include <filesystem>

#include <benchmark/benchmark.h>

#include "io/motor_log.hpp"
#include "optimize/motor_identification.hpp"
#include "tests/optimize/synthetic_motor_log.hpp"

namespace quadtune {
namespace {

std::filesystem::path SoV5Path() {
  const char* env = std::getenv("QUADTUNE_SHARED_DIR");
  const std::filesystem::path shared =
      env ? std::filesystem::path(env) : std::filesystem::path(__FILE__).parent_path() / ".." / ".." / "shared";
  return shared / "data" / "motor-logs" / "SO_V5_TimeConstant_Test_2023-12-16_130840.csv";
}

// Reading and converting the CSV (what the command does before the fit).
void BM_IdentifyReadLog_SoV5(benchmark::State& state) {
  const std::filesystem::path path = SoV5Path();
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("shared data not found: " + path.string()).c_str());
    return;
  }
  for (auto _ : state) {
    quadtune::MotorLog log = quadtune::ReadMotorLog(path, {});
    benchmark::DoNotOptimize(log);
  }
  state.SetItemsProcessed(state.iterations() * 8409);
}
BENCHMARK(BM_IdentifyReadLog_SoV5)->Unit(benchmark::kMillisecond);

// The whole identification: step detection, quality, grid + Ceres per step, joint fit, covariance.
void BM_Identify_SoV5(benchmark::State& state) {
  const std::filesystem::path path = SoV5Path();
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("shared data not found: " + path.string()).c_str());
    return;
  }
  const quadtune::MotorLog log = quadtune::ReadMotorLog(path, {});
  for (auto _ : state) {
    MotorIdentificationSummary s = IdentifyMotor(log.channels);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(log.channels[0].time_s.size()));
}
BENCHMARK(BM_Identify_SoV5)->Unit(benchmark::kMillisecond);

// 100 000 samples: 1 kHz-class logging (0.8 ms ± 40 %) for 80 s, a step every 0.64 s (124 steps),
// noise, glitches and quiet holes. state.range(0) = 1: per-step fits as well (the default), 0: the
// joint fit only.
void BM_Identify_Synthetic100k(benchmark::State& state) {
  test::SyntheticLogOptions o;
  o.mean_interval_s = 0.0008;
  o.hold_s = 0.64;
  o.steps = 124;
  o.plant_step_s = 1e-4;
  o.glitches = 20;
  o.quiet_gaps = 10;
  const MotorChannel log = test::MakeSyntheticLog({}, o);
  MotorIdentificationOptions options;
  options.fit_each_step = state.range(0) != 0;
  for (auto _ : state) {
    MotorIdentificationSummary s = IdentifyMotor({log}, options);
    benchmark::DoNotOptimize(s);
  }
  state.counters["samples"] = static_cast<double>(log.time_s.size());
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(log.time_s.size()));
}
BENCHMARK(BM_Identify_Synthetic100k)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace quadtune

