// Betaflight blackbox CSV (io/logs/blackbox_csv.hpp) from a stream: the summary, the topic, and the
// motor columns found from the names alone and from the values.
#include <sstream>

#include "io/logs/blackbox_csv.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 8 << 20, [](std::string_view bytes) {
    namespace logs = quadtune::logs;
    const std::string text(bytes);
    (void)logs::LooksLikeBlackboxCsv(text.substr(0, text.find('\n')));
    std::istringstream in(text);
    const logs::LogSummary summary = logs::ReadBlackboxCsvSummary(in, "fuzz.csv");
    std::istringstream again(text);
    const logs::Topic topic = logs::ReadBlackboxCsvTopic(again, "fuzz.csv");
    if (!summary.topics.empty()) (void)logs::FindBlackboxMotorColumns(summary.topics.front(), nullptr);
    (void)logs::FindBlackboxMotorColumns(topic.info, &topic);
  });
}
