// Any flight log (io/logs/log_file.hpp): the format detected from the first bytes, the summary from a
// stream with the airframe hints of its parameters (io/log_airframe.hpp, `quadtune log airframe`), then
// the first topics it lists with rows, as `quadtune log` reads standard input.
#include "io/log_airframe.hpp"
#include "io/logs/log_file.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  (void)quadtune::logs::DetectLogFormat(std::string_view(reinterpret_cast<const char*>(data), std::min<std::size_t>(size, 4096)));
  using quadtune::logs::ReadLogSummary, quadtune::logs::ReadLogTopic;
  const auto summary_and_hints = [](auto&... a) {
    quadtune::logs::LogSummary summary = ReadLogSummary(a...);
    (void)quadtune::AirframeHintsFromLog(summary);
    return summary;
  };
  return quadtune::fuzz::RunLog(data, size, "<stdin>", summary_and_hints, [](auto&... a) { return ReadLogTopic(a...); });
}
