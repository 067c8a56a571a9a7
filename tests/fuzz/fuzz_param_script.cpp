// PX4 startup scripts and QGC .params as parameters (io/logs/param_script.hpp), from a stream.
#include <sstream>

#include "io/logs/param_script.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 1 << 20, [](std::string_view bytes) {
    (void)quadtune::logs::LooksLikePx4ParamScript(bytes.substr(0, 4096));
    std::istringstream in{std::string(bytes)};
    std::vector<std::string> notes;
    (void)quadtune::logs::ReadPx4ParamScript(in, "fuzz.params", &notes);
  });
}
