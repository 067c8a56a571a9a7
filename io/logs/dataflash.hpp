// ArduPilot DataFlash (.bin) logs: the binary log AP_Logger writes on the flight controller.
//
// Format (ardupilot.org dev docs "Onboard Log format"; libraries/AP_Logger/LogStructure.h; pymavlink
// DFReader.py): a stream of messages, each 0xA3 0x95 <type byte> and then the fixed-length body of that
// type. FMT messages (type 128, 89 bytes) describe every type: its id, length (header included), name
// (char[4]), format string (char[16], one character per column) and comma-separated column labels
// (char[64]). FMTU gives each column of a type a unit id and a multiplier id, UNIT and MULT say what the
// ids mean; the column whose unit id is '#' is the instance column (IMU's `I`, BAT's `Inst`).
//
// What the reader gives (see flight_log.hpp for the shapes):
//   topics      one per (message type, instance) with at least one message; FMT, FMTU, UNIT, MULT, PARM
//               and MSG are topics too, so the counts are those of mavlogdump. Fields are the numeric
//               columns in log order, `a` (int16[32]) flattened as NAME[0]..NAME[31]; string columns
//               (n, N, Z) are not fields (MSG texts, PARM names and VER strings are kept elsewhere).
//   values      c C e E scaled by 0.01 and L by 1e-7, as the format character says; any other numeric
//               column multiplied by its FMTU multiplier, so every value is in the unit `units` names
//               (e.g. CTUN CRt in m/s where the raw value is cm/s). See dataflash.cpp, "Multipliers".
//               A type's FMTU applies to all its rows, those logged before it included (ArduPilot
//               writes some FMTUs after the first rows of their type; pymavlink applies them to the
//               whole log too).
//   time        TimeUS (µs) / 1e6 is time_s, and the TimeUS field is in seconds as well (its FMTU says
//               unit s, multiplier 1e-6); a message without TimeUS (FMT) takes the time of the last
//               TimeUS seen in the log (0 before the first). start/end_time_s: the earliest and latest
//               TimeUS. DataFlash marks no dropouts: `dropouts` stays empty.
//   parameters  the first PARM of each name; a PARM for a name already seen with another value, once
//               data other than FMT/FMTU/UNIT/MULT/PARM has been logged, is a ParameterChange.
//   messages    MSG texts (level -1: DataFlash gives none).
//   info        the string columns of VER (e.g. "VER.FWS" = "ArduCopter V4.6.2 (1ebd4d99)").
// Damage: a file cut mid-message gives every complete message, truncated_at_byte (where the cut message
// starts) and one warning. Bytes that do not start a known message are skipped up to the next 0xA3 0x95
// header of a defined type, as pymavlink does; the reader counts them and warns once, naming the first
// offset. A data message of a type that has no FMT is skipped the same way (its length is unknown) with
// one warning naming its offset: the header was lost, the rest of the flight is still readable. A FMT
// that cannot be right (length < 3, a length other than 3 + the sizes of its format characters, an
// unknown format character, labels not one per character) is a LogFormatError naming its offset.
#pragma once

#include <istream>
#include <string_view>

#include "io/logs/flight_log.hpp"

namespace quadtune::logs {

/// Whether `first_bytes` (the start of a file, any length) starts a DataFlash log: the FMT message that
/// describes FMT itself (0xA3 0x95 0x80, type 128, length 89, name "FMT"), as far as the bytes go.
bool LooksLikeDataflash(std::string_view first_bytes);

/// Reads the whole log once: topics with their row counts and times, parameters, parameter changes,
/// messages, warnings. Throws LogFormatError for a file that is not DataFlash or has an impossible FMT.
LogSummary ReadDataflashSummary(std::istream& in, std::string_view file_name, const ReadLimits& limits = {});

/// Reads the rows of one topic (message type name, e.g. "IMU") and instance (0 for types without an
/// instance column), streaming the file in blocks: memory stays near the size of that topic. Throws
/// LogFormatError as ReadDataflashSummary does, and when the log holds no row of that topic and instance.
Topic ReadDataflashTopic(std::istream& in, std::string_view file_name, std::string_view topic, int instance,
                         const ReadLimits& limits = {});

}  // namespace quadtune::logs
