// Airframe YAML (io/airframe_file.hpp): ReadAirframeFile on the input as a file; a file it accepts
// must also be written back (AirframeYaml) without throwing.
#include "io/airframe_file.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 1 << 20, [](std::string_view bytes) {
    const quadtune::AirframeFile file = quadtune::ReadAirframeFile(quadtune::fuzz::InputFile(bytes, "airframe.yaml"));
    (void)quadtune::AirframeYaml(file);
  });
}
