// Cases per second of `quadtune validate` on the default problem (dclipid_paper: the paper's step and
// sine, DCLIPID) with its bundled gains, on 1 and 2 threads: ValidateGains alone (loading and reports
// excluded). The goal: 10 000 cases in 30 s on 2 cores, i.e. 333 cases/s.
#include <benchmark/benchmark.h>

#include "io/gains_file.hpp"
#include "io/problem_file.hpp"
#include "optimize/validation.hpp"
#include "optimize/validation_wire.hpp"

namespace quadtune {
namespace {

void BM_Validate_DefaultProblem(benchmark::State& state) {
  const ProblemFile file = ReadProblemFile(DefaultProblemPath());
  const GainsFile gains = ReadGainsFile(DefaultProblemPath().parent_path() / "../gains/dclipid_paper_table1.yaml", "dclipid");
  ValidationOptions options;
  options.samples = 1000;
  options.threads = static_cast<int>(state.range(0));
  int failures = 0;
  for (auto _ : state) failures = ValidateGains(file.problem, gains.params, options).failures;
  state.SetItemsProcessed(state.iterations() * options.samples);  // items/s: cases per second
  state.counters["failures"] = failures;
}
BENCHMARK(BM_Validate_DefaultProblem)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// What `mpirun … quadtune validate` sends per case (docs/validation.md §5): the bytes of the wire format and
// the time to encode and decode them, on 1000 cases of the same problem.
void BM_ValidationWire_RoundTrip(benchmark::State& state) {
  const ProblemFile file = ReadProblemFile(DefaultProblemPath());
  const GainsFile gains = ReadGainsFile(DefaultProblemPath().parent_path() / "../gains/dclipid_paper_table1.yaml", "dclipid");
  ValidationOptions options;
  options.samples = 1000;
  options.threads = 2;
  const std::vector<ValidationCase> cases = ValidateGains(file.problem, gains.params, options).cases;
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string wire = EncodeValidationCases(cases);
    bytes = wire.size();
    benchmark::DoNotOptimize(DecodeValidationCases(wire));
  }
  state.SetItemsProcessed(state.iterations() * options.samples);  // items/s: cases encoded and decoded per second
  state.counters["bytes_per_case"] = static_cast<double>(bytes) / options.samples;
}
BENCHMARK(BM_ValidationWire_RoundTrip)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace quadtune
