// Any flight log by its path: the format recognised from the first bytes (ULog magic, DataFlash FMT
// header, a blackbox CSV header line), then the reader of that format. The stream forms read any
// istream in one pass (standard input: a summary, or one topic, not both).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "io/logs/flight_log.hpp"

namespace quadtune::logs {

enum class LogFormat { kUlog, kDataflash, kBlackboxCsv, kUnknown };

/// "ulog", "dataflash", "blackbox-csv" or "unknown".
[[nodiscard]] std::string_view LogFormatName(LogFormat format);

/// The format of a log from its first bytes (at least the first line for CSV; 64 bytes are plenty
/// for the binary formats).
[[nodiscard]] LogFormat DetectLogFormat(std::string_view first_bytes);

/// The format of the file at `path`. Throws LogFormatError when the file cannot be opened.
[[nodiscard]] LogFormat DetectLogFileFormat(const std::filesystem::path& path);

/// The summary of the log at `path`; LogFormatError naming the file when it is none of the formats.
[[nodiscard]] LogSummary ReadLogSummary(const std::filesystem::path& path);

/// One topic (ULog topic and multi_id, DataFlash message and instance; blackbox CSV has the one topic
/// "blackbox", instance 0) of the log at `path`.
[[nodiscard]] Topic ReadLogTopic(const std::filesystem::path& path, std::string_view topic, int instance);

/// The same from a stream; `file_name` names it in errors ("<stdin>").
[[nodiscard]] LogSummary ReadLogSummary(std::istream& in, const std::string& file_name);
[[nodiscard]] Topic ReadLogTopic(std::istream& in, const std::string& file_name, std::string_view topic, int instance);

}  // namespace quadtune::logs
