#include "firmware/current_parameters.hpp"

#include "firmware/ardupilot_file.hpp"
#include "firmware/betaflight_file.hpp"
#include "firmware/c_file.hpp"
#include "firmware/px4_file.hpp"
#include "io/input_error.hpp"
#include "io/logs/log_file.hpp"

namespace quadtune {

CurrentFile ReadCurrentParameters(const std::string& format, const std::filesystem::path& path,
                                  int betaflight_profile) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw MakeInputError(path, 0, "--current", "a parameter file or a flight log", "a directory");
  }
  const logs::LogFormat log_format =
      std::filesystem::is_regular_file(path) ? logs::DetectLogFileFormat(path) : logs::LogFormat::kUnknown;
  const bool ulog = log_format == logs::LogFormat::kUlog, dataflash = log_format == logs::LogFormat::kDataflash;
  if ((ulog && format != "px4") || (dataflash && format != "ardupilot")) {
    throw MakeInputError(path, 0, "--current",
                         "parameters of the firmware of --format " + format + " (a ULog goes with px4, a DataFlash "
                         "log with ardupilot)",
                         ulog ? "a PX4 ULog" : "an ArduPilot DataFlash log");
  }
  if (ulog || dataflash) return ReadCurrentFromLog(path);
  if (format == "px4") return ReadPx4Current(path);
  if (format == "ardupilot") return ReadArduPilotCurrent(path);
  if (format == "betaflight") return ReadBetaflightCurrent(path, betaflight_profile);
  return ReadCCurrent(path);
}

}  // namespace quadtune
