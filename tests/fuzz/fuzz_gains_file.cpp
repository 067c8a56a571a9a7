// Gains YAML (io/gains_file.hpp): ReadGainsFile for any family, on the placeholder airframe; a file it
// accepts must also be written back (GainsYaml) without throwing.
#include "io/gains_file.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 1 << 20, [](std::string_view bytes) {
    const quadtune::GainsFile file = quadtune::ReadGainsFile(quadtune::fuzz::InputFile(bytes, "gains.yaml"), "any");
    (void)quadtune::GainsYaml(file);
  });
}
