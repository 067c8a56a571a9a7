// ULog reader timings on sample.ulg (PX4 flight, 4.05 MB, 64 542 data messages; shared/data/ulog):
// the summary of the whole log, and one topic (sensor_combined, 17 070 rows of 17 fields) as
// columns. The file is read into memory once and each iteration parses it from an istream over
// that memory, so the figure (bytes_per_second, of log) is the reader's, not the disk's.
// The shared folder is found beside the checkout (from this file's path) or through the
// environment variable QUADTUNE_SHARED_DIR; without it these benchmarks report an error.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <streambuf>
#include <string>

#include <benchmark/benchmark.h>

#include "bench/log_bench_util.hpp"
#include "io/logs/ulog.hpp"

namespace quadtune {
namespace {

using bench::LoadSharedFile;
using bench::MemoryBuffer;

bool LoadSample(benchmark::State& state, std::string& bytes) { return LoadSharedFile(state, "ulog/sample.ulg", bytes); }

void BM_UlogReadSummary_sample(benchmark::State& state) {
  std::string bytes;
  if (!LoadSample(state, bytes)) return;
  for (auto _ : state) {
    MemoryBuffer buffer(bytes);
    std::istream in(&buffer);
    logs::LogSummary summary = logs::ReadUlogSummary(in, "sample.ulg");
    benchmark::DoNotOptimize(summary);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(BM_UlogReadSummary_sample)->Unit(benchmark::kMillisecond);

void BM_UlogReadTopic_sample_sensor_combined(benchmark::State& state) {
  std::string bytes;
  if (!LoadSample(state, bytes)) return;
  for (auto _ : state) {
    MemoryBuffer buffer(bytes);
    std::istream in(&buffer);
    logs::Topic topic = logs::ReadUlogTopic(in, "sample.ulg", "sensor_combined", 0);
    benchmark::DoNotOptimize(topic);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(BM_UlogReadTopic_sample_sensor_combined)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace quadtune
