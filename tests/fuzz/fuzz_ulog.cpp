// PX4 ULog (io/logs/ulog.hpp) from a stream: the summary, then the first topics it lists with rows.
#include <sstream>

#include "io/logs/ulog.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 8 << 20, [](std::string_view bytes) {
    const std::string text(bytes);
    std::istringstream in(text);
    const quadtune::logs::LogSummary summary = quadtune::logs::ReadUlogSummary(in, "fuzz.ulg");
    quadtune::fuzz::ReadListedTopics(summary, [&](const std::string& topic, int instance) {
      std::istringstream again(text);
      return quadtune::logs::ReadUlogTopic(again, "fuzz.ulg", topic, instance);
    });
  });
}
