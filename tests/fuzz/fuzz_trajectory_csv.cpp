// The commands CSV of `simulate --commands` (io/trajectory_csv.hpp ReadCommandCsv): t_s and
// cmd1_rad_s..cmd4_rad_s, or t_s and thr1..thr4.
#include "io/trajectory_csv.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 8 << 20, [](std::string_view bytes) {
    (void)quadtune::ReadCommandCsv(quadtune::fuzz::InputFile(bytes, "commands.csv"));
  });
}
