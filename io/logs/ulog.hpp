// PX4 ULog reader: the summary of a log and any one topic as columns of doubles (flight_log.hpp).
// Format: PX4 "ULog File Format" (PX4-Autopilot docs/en/dev_log/ulog_file_format.md, the page
// docs.px4.io/main/en/dev_log/ulog_file_format; summary in docs/logs.md).
//
// What the reader makes of the format (the figures match pyulog's where pyulog has one):
//   * Header: the 7-byte magic, the version byte (any version is read; one above 1 adds a warning)
//     and the start timestamp [us] -> LogSummary::start_time_s.
//   * 'B' flag bits: an incompatible flag other than DATA_APPENDED is an error. With DATA_APPENDED,
//     the data up to appended_offsets[0] is read, a message cut by that offset is dropped (one
//     warning), and reading goes on at the offset (then likewise at [1], [2]).
//   * 'F' formats: nested types by name, used before they are defined or not; a cycle, nesting deeper
//     than ReadLimits::max_nesting_depth, a message larger than max_message_bytes or more fields than
//     max_fields_per_topic are errors, found before anything is allocated. Formats are checked when a
//     subscription ('A') uses them, so an unused broken format is no error.
//   * Fields: flattened as pyulog names them: `control[3]`, `esc[0].esc_rpm` (an array of length 1
//     has no index, as in pyulog). `timestamp` is a column too. Fields whose name starts with
//     `_padding` are not fields (their bytes are skipped), and a D message may leave out trailing
//     top-level padding. char[n] arrays are n columns `name[0]`..`name[n-1]` holding the byte as a
//     signed 8-bit number, which is what pyulog does (its field counts in the reference files include
//     them); bool is its byte (0 or 1 in a valid log).
//   * Topic rows: time_s = timestamp field [us] * 1e-6; first/last_time_s are those of the first and
//     last row in log order. Subscriptions with the same name and multi_id are one topic. A topic
//     subscribed but never logged is listed with rows == 0.
//   * end_time_s: the latest D-message timestamp, and at least the header's (pyulog's last_timestamp).
//     A parameter change ('P' after the first 'A'/'L'/'C') and a dropout ('O') get that running
//     latest timestamp as their time.
//   * Parameters: the 'P' values of the definitions section, float32 widened exactly, int32 exact.
//     default_value: the 'Q' default for the current configuration (bit 1) where the log gives one,
//     else the system default (bit 0); when the log says it has default parameters (compat flag
//     DEFAULT_PARAMETERS) and gives none for a parameter, the default is its value, as the spec says.
//   * Info: 'I' as key name -> value (char[n] as text, numbers in decimal, other arrays as hex);
//     'M' parts with is_continued joined, separate 'M' entries of one key joined with '\n'.
//   * Messages: 'L' (tag unset) and 'C' (tag set), level '0'..'7' -> 0..7, else -1.
//   * 'S' sync messages are skipped (no resynchronisation is attempted); 'R' ends a subscription.
//   * Unknown message types are skipped by their length (one warning per type).
//   * A D message for an msg_id with no subscription, or of a size its format does not allow, is
//     skipped with one warning per msg_id or topic (pyulog too skips both and goes on); the rest of
//     the file is read.
//   * A file cut mid-message (or in the 16-byte header) is no error: truncated_at_byte is the offset of
//     the first byte not read as part of a complete message (the start of the cut message, 0 for a cut
//     header), and one warning says so.
// Errors (LogFormatError, one line "FILE: byte OFFSET: expected ..., found ..."): a wrong magic, an
// empty input, an unknown incompatible flag, a malformed format, a format naming an unknown type, a
// cycle or too deep nesting, a format over the ReadLimits (or more than 2^18 fields over all topics),
// a subscribed format without `uint64_t timestamp`, a parameter not int32_t/float, a length running
// past the end of its message (a key, a value, a fixed field), appended_offsets out of order.
#pragma once

#include <istream>
#include <string_view>

#include "io/logs/flight_log.hpp"

namespace quadtune::logs {

/// True when `first_bytes` starts with the ULog file magic "ULog" 01 12 35 (7 bytes).
[[nodiscard]] bool LooksLikeUlog(std::string_view first_bytes);

/// Reads the whole log from `in` (any istream: a file, a pipe, a string) in large blocks and keeps
/// no topic data, only each topic's field names, row count and first/last timestamp.
/// @param file_name  used only in error and warning lines.
[[nodiscard]] LogSummary ReadUlogSummary(std::istream& in, std::string_view file_name,
                                         const ReadLimits& limits = {});

/// Reads the rows of one topic and instance (ULog multi_id), streaming the file in blocks: memory is
/// that topic's columns plus a block. Throws LogFormatError naming the topics that exist when the
/// log has no subscription of `topic` with that instance.
[[nodiscard]] Topic ReadUlogTopic(std::istream& in, std::string_view file_name, std::string_view topic,
                                  int instance, const ReadLimits& limits = {});

}  // namespace quadtune::logs
