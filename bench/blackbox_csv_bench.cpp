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

#include "io/logs/blackbox_csv.hpp"

namespace quadtune {
namespace {

class TextBuffer : public std::streambuf {
 public:
  explicit TextBuffer(std::string& bytes) { setg(bytes.data(), bytes.data(), bytes.data() + bytes.size()); }
};

bool LoadFlightLog(benchmark::State& state, std::string& bytes) {
  const char* env = std::getenv("QUADTUNE_SHARED_DIR");
  const std::filesystem::path shared =
      env ? std::filesystem::path(env) : std::filesystem::path(__FILE__).parent_path() / ".." / ".." / "shared";
  const std::filesystem::path path = shared / "data" / "flight-logs" / "LOG00258_flight.csv";
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    state.SkipWithError(("shared data not found: " + path.string()).c_str());
    return false;
  }
  bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return true;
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
