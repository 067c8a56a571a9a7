// DataFlash reader throughput (goal: 300 MB/s of log per core). The real ArduCopter log
// (../shared/data/dataflash/backend_log_80k.bin, 80 KiB: mostly header) and a synthetic 64 MiB log made
// in memory by repeating the real log's data messages after its header, read from an istringstream.
// The shared folder is found beside the checkout (from this file's path) or through the environment
// variable QUADTUNE_SHARED_DIR; without it the benchmarks report an error.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include <benchmark/benchmark.h>

#include "io/logs/dataflash.hpp"

namespace quadtune::logs {
namespace {

std::filesystem::path BackendLogPath() {
  const char* env = std::getenv("QUADTUNE_SHARED_DIR");
  const std::filesystem::path shared =
      env ? std::filesystem::path(env) : std::filesystem::path(__FILE__).parent_path() / ".." / ".." / "shared";
  return shared / "data" / "dataflash" / "backend_log_80k.bin";
}

std::string ReadFileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The real log up to its last complete message, then its messages other than FMT/FMTU/UNIT/MULT/PARM
/// repeated until the log is `target_bytes` long: a long flight of the same vehicle.
std::string SyntheticLargeLog(const std::string& real, std::size_t target_bytes) {
  std::istringstream in(real);
  const LogSummary s = ReadDataflashSummary(in, "real");
  const std::size_t complete = s.truncated_at_byte.value_or(real.size());
  // Walk the messages by the lengths their FMTs give, keeping those of the data types.
  std::string data;
  {
    std::size_t at = 0;
    unsigned lengths[256] = {};
    bool header_type[256] = {};
    while (at + 3 <= complete) {
      const auto type = static_cast<unsigned char>(real[at + 2]);
      if (type == 0x80) {
        const auto defined = static_cast<unsigned char>(real[at + 3]);
        lengths[defined] = static_cast<unsigned char>(real[at + 4]);
        const std::string name(real.data() + at + 5, 4);
        header_type[defined] = name.rfind("FMT", 0) == 0 || name.rfind("UNIT", 0) == 0 ||
                               name.rfind("MULT", 0) == 0 || name.rfind("PARM", 0) == 0;
        lengths[0x80] = 89;
        header_type[0x80] = true;
      }
      const unsigned length = lengths[type];
      if (length == 0) break;
      if (!header_type[type]) data.append(real, at, length);
      at += length;
    }
  }
  std::string log = real.substr(0, complete);
  while (log.size() < target_bytes) log += data;
  return log;
}

const std::string& RealLog() {
  static const std::string bytes = ReadFileBytes(BackendLogPath());
  return bytes;
}

const std::string& LargeLog() {
  static const std::string bytes = SyntheticLargeLog(RealLog(), std::size_t{64} << 20);
  return bytes;
}

void BM_DataflashReadSummary_backend_log_80k(benchmark::State& state) {
  if (!std::filesystem::exists(BackendLogPath())) {
    state.SkipWithError(("shared data not found: " + BackendLogPath().string()).c_str());
    return;
  }
  const std::string& bytes = RealLog();
  for (auto _ : state) {
    std::istringstream in(bytes);
    LogSummary s = ReadDataflashSummary(in, "backend_log_80k.bin");
    benchmark::DoNotOptimize(s);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(BM_DataflashReadSummary_backend_log_80k)->Unit(benchmark::kMicrosecond);

void BM_DataflashReadTopic_IMU(benchmark::State& state) {
  if (!std::filesystem::exists(BackendLogPath())) {
    state.SkipWithError(("shared data not found: " + BackendLogPath().string()).c_str());
    return;
  }
  const std::string& bytes = RealLog();
  for (auto _ : state) {
    std::istringstream in(bytes);
    Topic t = ReadDataflashTopic(in, "backend_log_80k.bin", "IMU", 0);
    benchmark::DoNotOptimize(t);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(BM_DataflashReadTopic_IMU)->Unit(benchmark::kMicrosecond);

void BM_DataflashReadSummary_synthetic_64MiB(benchmark::State& state) {
  if (!std::filesystem::exists(BackendLogPath())) {
    state.SkipWithError(("shared data not found: " + BackendLogPath().string()).c_str());
    return;
  }
  const std::string& bytes = LargeLog();
  for (auto _ : state) {
    std::istringstream in(bytes);
    LogSummary s = ReadDataflashSummary(in, "synthetic.bin");
    benchmark::DoNotOptimize(s);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(BM_DataflashReadSummary_synthetic_64MiB)->Unit(benchmark::kMillisecond);

void BM_DataflashReadTopic_IMU_synthetic_64MiB(benchmark::State& state) {
  if (!std::filesystem::exists(BackendLogPath())) {
    state.SkipWithError(("shared data not found: " + BackendLogPath().string()).c_str());
    return;
  }
  const std::string& bytes = LargeLog();
  for (auto _ : state) {
    std::istringstream in(bytes);
    Topic t = ReadDataflashTopic(in, "synthetic.bin", "IMU", 0);
    benchmark::DoNotOptimize(t);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(BM_DataflashReadTopic_IMU_synthetic_64MiB)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace quadtune::logs

