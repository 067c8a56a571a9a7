// Parameter values from PX4's text files, for `export --current`:
//  * PX4 startup scripts: airframe files (ROMFS/px4fmu_common/init.d/airframes/4001_quad_x, ...) and the
//    SD card's etc/config.txt. Only the param module's setting commands are read (PX4 `param` usage:
//    `param set <param_name> <value> [fail]`, `param set-default [-s] <param_name> <value> [fail]`);
//    every other line (shebang, `# @name ...` comments, `. ${R}etc/init.d/rc.mc_defaults`,
//    `set VEHICLE_TYPE mc`, `if ...`/`fi`, blank lines) is skipped and counted in the notes.
//  * QGroundControl's saved parameter files (.params): `#` header lines, then one parameter per line,
//    tab-separated `Vehicle-Id Component-Id Name Value Type` with Type a MAV_PARAM_TYPE (1..8 integers,
//    9 REAL32, 10 REAL64).
// Lines of both kinds may appear in one file; a later line for the same name wins, as when the script runs.
#pragma once

#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "io/logs/flight_log.hpp"

namespace quadtune::logs {

/// The parameters the file sets, sorted by name. `param set-default` gives value and default_value;
/// `param set` the value (a later set-default then changes only the default, as PX4 keeps a value set
/// by hand). is_integer: the value is written without a decimal point or exponent (scripts), or its
/// MAV_PARAM_TYPE is an integer type (.params). Notes (may be nullptr): one line each — lines read and
/// skipped, values set again, param lines inside if/fi applied unconditionally.
/// Throws LogFormatError ("FILE:LINE: expected …, found …") for `param set` without a name or value,
/// a value that is not a number (shell variables such as $VALUE included), or a malformed .params line.
std::vector<Parameter> ReadPx4ParamScript(std::istream& in, std::string_view file_name,
                                          std::vector<std::string>* notes);

/// True when the text (the first few KiB of a file) has a `param set`/`param set-default` line, a PX4
/// airframe mark (`# @name`, `. ${R}etc/init.d/`), or QGC's .params header or data lines.
bool LooksLikePx4ParamScript(std::string_view text_start);

}  // namespace quadtune::logs
