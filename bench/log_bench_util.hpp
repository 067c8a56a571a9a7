// What the flight-log reader benchmarks share: the shared data folder (beside the checkout, or
// QUADTUNE_SHARED_DIR) and a file read once into memory and parsed from an istream over it, so that the
// figure is the reader's, not the disk's.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <streambuf>
#include <string>

#include <benchmark/benchmark.h>

namespace quadtune::bench {

inline std::filesystem::path SharedDataPath(const std::string& relative) {
  const char* env = std::getenv("QUADTUNE_SHARED_DIR");
  const std::filesystem::path shared =
      env ? std::filesystem::path(env) : std::filesystem::path(__FILE__).parent_path() / ".." / ".." / "shared";
  return shared / "data" / relative;
}

/// An istream's buffer over bytes already in memory (no copy per iteration, unlike istringstream).
class MemoryBuffer : public std::streambuf {
 public:
  explicit MemoryBuffer(std::string& bytes) { setg(bytes.data(), bytes.data(), bytes.data() + bytes.size()); }
};

/// The bytes of shared/data/`relative`; false (and the benchmark marked as skipped) when it is absent.
inline bool LoadSharedFile(benchmark::State& state, const std::string& relative, std::string& bytes) {
  const std::filesystem::path path = SharedDataPath(relative);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    state.SkipWithError(("shared data not found: " + path.string()).c_str());
    return false;
  }
  bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return true;
}

}  // namespace quadtune::bench
