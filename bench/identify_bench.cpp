// Identification timings: the SO_V5 thrust-stand log (../shared/data/motor-logs, 8409 rows, 27 steps; goal
// < 100 ms for the motor fit), a synthetic 100 000-sample motor log from the project's plant, and the whole
// vehicle from the LOG00258 throw (../shared/data/flight-logs; goal < 1 s for 8 s at 504 Hz).
// The shared folder is found beside the checkout (from this file's path) or through the environment
// variable QUADTUNE_SHARED_DIR; without it the SO_V5 benchmarks report an error and the others run.
#include <filesystem>

#include <benchmark/benchmark.h>

#include "bench/log_bench_util.hpp"
#include "io/log_vehicle.hpp"
#include "io/motor_log.hpp"
#include "optimize/motor_identification.hpp"
#include "optimize/vehicle_identification.hpp"
#include "tests/optimize/synthetic_motor_log.hpp"

namespace quadtune {
namespace {

std::filesystem::path SoV5Path() { return bench::SharedDataPath("motor-logs/SO_V5_TimeConstant_Test_2023-12-16_130840.csv"); }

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

// The whole vehicle from the 504 Hz throw LOG00258 (../shared/data/flight-logs): state.range(0) = 0 the throw
// window 1.1-1.95 s (428 samples), 1 release to landing 1.1-8.25 s (3600 samples, the "8 s, 504 Hz log in
// under 1 s" of the vehicle identification). Reading the CSV is not timed.
void BM_IdentifyVehicle_Log00258(benchmark::State& state) {
  const std::filesystem::path path = bench::SharedDataPath("flight-logs/LOG00258_flight.csv");
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("shared data not found: " + path.string()).c_str());
    return;
  }
  VehicleLogRequest request;
  request.gyro_lowpass_cutoff_hz = 100.0;  // PROVENANCE.md: PT1 at 100 Hz before the log
  const VehicleLog log = ReadVehicleLog(path, request).log;
  VehicleIdentificationOptions options;
  options.start_s = 1.1;
  options.end_s = state.range(0) == 0 ? 1.95 : 8.25;
  std::int64_t samples = 0;
  for (const double t : log.time_s) samples += t >= options.start_s && t <= options.end_s;
  for (auto _ : state) {
    VehicleIdentificationSummary s = IdentifyVehicle(log, options);
    benchmark::DoNotOptimize(s);
  }
  state.counters["samples"] = static_cast<double>(samples);
  state.SetItemsProcessed(state.iterations() * samples);
}
BENCHMARK(BM_IdentifyVehicle_Log00258)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace quadtune

