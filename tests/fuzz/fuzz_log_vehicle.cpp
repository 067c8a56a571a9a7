// A flight log as a VehicleLog for `identify --vehicle` (io/log_vehicle.hpp) from the input as a file:
// blackbox CSV, ULog or DataFlash, with the options left to the log (poles, gyro cut-off).
#include "io/log_vehicle.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 8 << 20, [](std::string_view bytes) {
    (void)quadtune::ReadVehicleLog(quadtune::fuzz::InputFile(bytes, "vehicle.log"), {});
  });
}
