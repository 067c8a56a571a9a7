// DCLIPID C parameter headers as current parameters for `export --format c --current`
// (firmware/c_file.hpp ReadCCurrent): `.field = value,` lines, values over several lines until braces balance.
#include "firmware/c_file.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 1 << 20, [](std::string_view bytes) {
    (void)quadtune::ReadCCurrent(quadtune::fuzz::InputFile(bytes, "current.h"));
  });
}
