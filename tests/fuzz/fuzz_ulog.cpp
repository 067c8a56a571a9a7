// PX4 ULog (io/logs/ulog.hpp) from a stream: the summary, then the first topics it lists with rows.
#include "io/logs/ulog.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  using quadtune::logs::ReadUlogSummary, quadtune::logs::ReadUlogTopic;
  return quadtune::fuzz::RunLog(data, size, "fuzz.ulg", [](auto&... a) { return ReadUlogSummary(a...); },
                                [](auto&... a) { return ReadUlogTopic(a...); });
}
