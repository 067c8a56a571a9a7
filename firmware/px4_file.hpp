// PX4 parameter files (docs/firmware.md §1.1): QGroundControl `.params` (comment header, then one row per
// parameter "VEHICLE-ID<TAB>COMPONENT-ID<TAB>NAME<TAB>VALUE<TAB>TYPE", type 9 REAL32 or 6 INT32), or
// `param set NAME VALUE` lines for the SD card's etc/config.txt (UNIX line endings).
#pragma once

#include <filesystem>
#include <string>

#include "firmware/parameters.hpp"

namespace quadtune {

enum class Px4Style { kParams, kConfig };

struct Px4FileOptions {
  Px4Style style = Px4Style::kParams;
  int vehicle_id = 1;    ///< must equal the vehicle's MAV_SYS_ID or QGC refuses the whole file
  int component_id = 1;
};

std::string Px4FileText(const ExportPlan& plan, const ExportSource& source, const Px4FileOptions& options);

/// Reads a file saved from a PX4 vehicle: QGC .params rows, or `param set` / `param set-default` lines
/// (comments '#' and blank lines skipped, CR LF accepted). Throws InputError "FILE:LINE: …" for anything
/// else, a row with another vehicle id than the first, or a type other than 6 or 9.
CurrentFile ReadPx4Current(const std::filesystem::path& path);

}  // namespace quadtune
