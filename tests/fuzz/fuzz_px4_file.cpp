// PX4 current parameters for `export --current` (firmware/px4_file.hpp ReadPx4Current): QGC .params
// rows and `param set` lines.
#include "firmware/px4_file.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 1 << 20, [](std::string_view bytes) {
    (void)quadtune::ReadPx4Current(quadtune::fuzz::InputFile(bytes, "current.params"));
  });
}
