// Motor logs for identify (io/motor_log.hpp): the input read twice, as `--format auto` (every detection
// branch: ULog, DataFlash, blackbox CSV, RCbenchmark/Tyto, any CSV) and as `--format csv` with the
// columns time, command and speed named (units guessed from the header and the values).
#include "io/motor_log.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int QUADTUNE_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  return quadtune::fuzz::Run(data, size, 8 << 20, [](std::string_view bytes) {
    const std::filesystem::path path = quadtune::fuzz::InputFile(bytes, "motor_log");
    quadtune::fuzz::Refusable([&] { (void)quadtune::ReadMotorLog(path, {}); });
    quadtune::MotorLogRequest mapped;
    mapped.format = "csv";
    mapped.time_column = "time";
    mapped.command_columns = {"command"};
    mapped.speed_columns = {"speed"};
    (void)quadtune::ReadMotorLog(path, mapped);
  });
}
