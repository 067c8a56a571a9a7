// The tune checkpoint (io/checkpoint.hpp) resumed: fingerprint "fuzz", parameters kp and ki (the seeds
// in tests/fuzz/seeds/checkpoint have that first line and header); a point read must be found again.
#include <Eigen/Core>

#include "io/checkpoint.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 1 << 20, [](std::string_view bytes) {
    const quadtune::Checkpoint checkpoint(quadtune::fuzz::InputFile(bytes, "checkpoint.csv"),
                                          quadtune::Checkpoint::Mode::kResume, "fuzz", {"kp", "ki"});
    (void)checkpoint.Find(Eigen::Vector2d(1.0, 2.0));
  });
}
