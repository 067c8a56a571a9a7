// ArduPilot current parameters for `export --current` (firmware/ardupilot_file.hpp): NAME,VALUE /
// NAME VALUE / NAME=VALUE lines and QGC .params rows.
#include "firmware/ardupilot_file.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 1 << 20, [](std::string_view bytes) {
    (void)quadtune::ReadArduPilotCurrent(quadtune::fuzz::InputFile(bytes, "current.parm"));
  });
}
