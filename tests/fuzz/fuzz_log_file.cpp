// Any flight log (io/logs/log_file.hpp): the format detected from the first bytes, the summary from a
// stream, then the first topics it lists with rows, as `quadtune log` reads standard input.
#include <sstream>

#include "io/logs/log_file.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 8 << 20, [](std::string_view bytes) {
    namespace logs = quadtune::logs;
    const std::string text(bytes);
    (void)logs::DetectLogFormat(bytes.substr(0, 4096));
    std::istringstream in(text);
    const logs::LogSummary summary = logs::ReadLogSummary(in, "<stdin>");
    quadtune::fuzz::ReadListedTopics(summary, [&](const std::string& topic, int instance) {
      std::istringstream again(text);
      return logs::ReadLogTopic(again, "<stdin>", topic, instance);
    });
  });
}
