// Betaflight current parameters for `export --current` (firmware/betaflight_file.hpp): `diff`/`dump`
// CLI text, read for PID profile 0 and profile 2 (lines after a `profile` command count only for theirs).
#include "firmware/betaflight_file.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 1 << 20, [](std::string_view bytes) {
    const std::filesystem::path path = quadtune::fuzz::InputFile(bytes, "current.txt");
    quadtune::fuzz::Refusable([&] { (void)quadtune::ReadBetaflightCurrent(path, 0); });
    (void)quadtune::ReadBetaflightCurrent(path, 2);
  });
}
