// Blackbox CSV reader timings on LOG00258_flight.csv (INDIflight extract, 639 kB, 4280 rows of 20
// columns; shared/data/flight-logs): the summary and the one topic as columns, parsed from memory
// (bytes_per_second is of log text). Parsing decimal text is the bound (std::from_chars per cell).
// The shared folder is found beside the checkout or through QUADTUNE_SHARED_DIR; without it these
// benchmarks report an error.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <streambuf>
#include <string>

#include <benchmark/benchmark.h>

#include "bench/log_bench_util.hpp"
#include "io/logs/blackbox_csv.hpp"

namespace quadtune {
namespace {

using TextBuffer = bench::MemoryBuffer;

bool LoadFlightLog(benchmark::State& state, std::string& bytes) {
  return bench::LoadSharedFile(state, "flight-logs/LOG00258_flight.csv", bytes);
}

void BM_BlackboxCsvReadSummary_LOG00258(benchmark::State& state) {
  std::string bytes;
  if (!LoadFlightLog(state, bytes)) return;
  for (auto _ : state) {
    TextBuffer buffer(bytes);
    std::istream in(&buffer);
    logs::LogSummary summary = logs::ReadBlackboxCsvSummary(in, "LOG00258_flight.csv");
    benchmark::DoNotOptimize(summary);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(BM_BlackboxCsvReadSummary_LOG00258)->Unit(benchmark::kMillisecond);

void BM_BlackboxCsvReadTopic_LOG00258(benchmark::State& state) {
  std::string bytes;
  if (!LoadFlightLog(state, bytes)) return;
  for (auto _ : state) {
    TextBuffer buffer(bytes);
    std::istream in(&buffer);
    logs::Topic topic = logs::ReadBlackboxCsvTopic(in, "LOG00258_flight.csv");
    benchmark::DoNotOptimize(topic);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(BM_BlackboxCsvReadTopic_LOG00258)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace quadtune
