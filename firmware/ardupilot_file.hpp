// ArduPilot parameter files (docs/firmware.md §2.1): `NAME,VALUE` lines with '#' comments, which Mission
// Planner, MAVProxy and the firmware's own defaults parser (AP_Param, tokens split on ", =\t") all read.
#pragma once

#include <filesystem>
#include <string>

#include "firmware/parameters.hpp"

namespace quadtune {

std::string ArduPilotFileText(const ExportPlan& plan, const ExportSource& source);

/// Reads a file saved from an ArduPilot vehicle: `NAME VALUE` / `NAME,VALUE` / `NAME=VALUE` lines
/// (MAVProxy, Mission Planner), or QGC .params rows (5 TAB-separated fields); '#' starts a comment.
/// Throws InputError "FILE:LINE: …" for anything else.
CurrentFile ReadArduPilotCurrent(const std::filesystem::path& path);

}  // namespace quadtune
