// ArduPilot DataFlash (io/logs/dataflash.hpp) from a stream: the summary, then the first topics it
// lists with rows.
#include "io/logs/dataflash.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  using quadtune::logs::ReadDataflashSummary, quadtune::logs::ReadDataflashTopic;
  return quadtune::fuzz::RunLog(data, size, "fuzz.bin", [](auto&... a) { return ReadDataflashSummary(a...); },
                                [](auto&... a) { return ReadDataflashTopic(a...); });
}
