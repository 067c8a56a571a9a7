// Betaflight CLI text (docs/firmware.md §3.1): '#' comments, `profile N`, `set NAME = VALUE` lines, `save`.
#pragma once

#include <filesystem>
#include <string>

#include "firmware/parameters.hpp"

namespace quadtune {

/// `profile` selects the PID profile the lines change (Betaflight has 0..3).
std::string BetaflightFileText(const ExportPlan& plan, const ExportSource& source, int profile);

/// Reads the output of Betaflight's `diff` or `dump`: `set NAME = VALUE` lines of PID profile
/// `profile` (lines before any `profile` command count too), other CLI commands and '#' comments
/// skipped. Throws InputError "FILE:LINE: …" for a line that is not a Betaflight CLI command, or a `set`
/// of a gain without a number.
CurrentFile ReadBetaflightCurrent(const std::filesystem::path& path, int profile);

}  // namespace quadtune
