// The parameters a vehicle holds now (`--current` of export and init), from whichever file the user has:
// a PX4 .params / airframe script, a PX4 ULog, an ArduPilot .param or DataFlash log, a Betaflight
// `diff all`, or a DCLIPID C header.
#pragma once

#include <filesystem>
#include <string>

#include "firmware/parameters.hpp"

namespace quadtune {

/// Reads `path` as the current parameters of the firmware of export's `format` (px4, ardupilot,
/// betaflight, c); `betaflight_profile` picks the PID profile of a `diff all`. A ULog goes with px4 and
/// a DataFlash log with ardupilot: another pairing, or a file of none of the formats, throws InputError
/// naming the file.
CurrentFile ReadCurrentParameters(const std::string& format, const std::filesystem::path& path,
                                  int betaflight_profile = 0);

}  // namespace quadtune
