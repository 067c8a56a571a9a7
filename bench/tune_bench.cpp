// Wall time and evaluations per second of tuning each bundled problem (configs/problems/*.yaml) with its
// own optimizer settings, on 1 and 2 threads: what `quadtune tune --problem P --threads T` spends in
// the search (loading, reports and plots excluded). One iteration each (a tune is seconds to minutes).
// QUADTUNE_TUNE_BENCH_BUDGET=N replaces every problem's budget by N evaluations split 2:1 (as --budget);
// QUADTUNE_TUNE_BENCH_LANES=0 flies every run one by one instead of as SIMD lanes where the controller has
// a lane form (Objective::set_use_lanes; the same results to the bit, for comparing the time). Also the
// bytes an evaluation's results take on the wire of a tune over MPI.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "io/problem_file.hpp"
#include "cost/objective.hpp"
#include "optimize/tuner.hpp"
#include "optimize/validation_wire.hpp"

namespace quadtune {
namespace {

void BM_Tune(benchmark::State& state, const char* problem) {
  const quadtune::ProblemFile file = quadtune::ReadProblemFile(quadtune::ResolveProblemPath(problem));
  TunerOptions options = file.options;
  options.threads = static_cast<int>(state.range(0));
  if (const char* budget = std::getenv("QUADTUNE_TUNE_BENCH_BUDGET"); budget != nullptr && std::atoi(budget) >= 2) {
    const int n = std::atoi(budget);
    options.global.max_evaluations = static_cast<int>(std::lround(2.0 * n / 3.0));
    options.local.max_evaluations = n - options.global.max_evaluations;
  }
  Objective objective(file.problem);
  if (const char* lanes = std::getenv("QUADTUNE_TUNE_BENCH_LANES"); lanes != nullptr) {
    objective.set_use_lanes(std::string(lanes) != "0");
  }
  TunerSummary summary;
  for (auto _ : state) summary = Tune(objective, options);
  state.SetItemsProcessed(state.iterations() * summary.evaluations);  // items/s: evaluations per second
  state.counters["evaluations"] = summary.evaluations;
  state.counters["runs_per_evaluation"] = objective.runs_per_evaluation();
  state.counters["initial_cost"] = summary.initial_cost;
  state.counters["best_cost"] = summary.best_cost;
  state.SetLabel(options.global.algorithm + " " + std::to_string(options.global.max_evaluations) + " + " +
                 options.local.algorithm + " " + std::to_string(options.local.max_evaluations));
}

#define QUADTUNE_TUNE_BENCHMARK(problem)                                                                   \
  BENCHMARK_CAPTURE(BM_Tune, problem, #problem)                                                            \
      ->ArgName("threads")->Arg(1)->Arg(2)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond)

QUADTUNE_TUNE_BENCHMARK(dclipid_paper);
QUADTUNE_TUNE_BENCHMARK(cascade_paper);
QUADTUNE_TUNE_BENCHMARK(cascade_robust_lag);
QUADTUNE_TUNE_BENCHMARK(cascade_px4_x500);
QUADTUNE_TUNE_BENCHMARK(cascade_lag_margins);

// What `mpirun … quadtune tune` exchanges per evaluation (docs/validation.md §7): the shares of every run
// and margin loop of one evaluation (as if one rank had flown them all; each further rank adds its own
// 22-byte header and stop flags), and the time to encode and decode them.
void BM_EvaluationShare_RoundTrip(benchmark::State& state, const char* problem) {
  const quadtune::ProblemFile file = quadtune::ReadProblemFile(quadtune::ResolveProblemPath(problem));
  const Objective objective(file.problem);
  const Evaluation e = objective.EvaluateDetailed(objective.InitialVector(), 2);
  const HardLimits& limits = file.problem.limits;
  const EvaluationShare all{.margin_violations = std::vector<double>(limits.HasMarginLimits() ? limits.margin_loops.size() : 0, 0.5),
                            .runs = e.runs};
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string wire = EncodeEvaluationShare(all);
    bytes = wire.size() + 2;  // + the stop flag and signal (app/tune_command.cpp)
    benchmark::DoNotOptimize(DecodeEvaluationShare(wire));
  }
  state.counters["bytes_per_evaluation"] = static_cast<double>(bytes);
  state.counters["runs_per_evaluation"] = static_cast<double>(e.runs.size());
}
BENCHMARK_CAPTURE(BM_EvaluationShare_RoundTrip, cascade_robust_lag, "cascade_robust_lag")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_EvaluationShare_RoundTrip, cascade_lag_margins, "cascade_lag_margins")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace quadtune
