// What every flight-log reader (PX4 ULog, ArduPilot DataFlash, Betaflight blackbox CSV) gives back:
// a summary of the log (topics, parameters, messages, dropouts, where a cut file stops) and any one
// topic as columns of doubles with its timestamps in seconds. No printing, no command-line knowledge.
//
// Vocabulary, the same for the three formats:
//   topic     a ULog message format with a subscription (`sensor_combined`), a DataFlash message type
//             (`RCOU`), the one frame type of a blackbox CSV (`blackbox`);
//   instance  ULog's multi_id, DataFlash's instance column (`I`, e.g. ESC number), 0 otherwise;
//   field     one column of doubles; arrays and nested types are flattened the way pyulog and
//             mavlogdump name them: `control[3]`, `esc[0].esc_rpm`; padding is not a field.
// Errors: LogFormatError, whose what() is ONE line naming the file (as given to the reader), the byte
// offset (or line for CSV) and what was expected. A file cut mid-message is not an error: every complete
// message is read and `truncated_at_byte` says where the file stops.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace quadtune::logs {

/// The log is not in the format it claims (one line: FILE: byte OFFSET: expected …, found …).
class LogFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Limits that keep a hostile file from claiming unbounded memory or time.
struct ReadLimits {
  std::size_t max_message_bytes = 1 << 20;  ///< one message (ULog's is uint16 anyway)
  std::size_t max_fields_per_topic = 4096;  ///< after flattening arrays and nested types
  int max_nesting_depth = 16;               ///< ULog nested formats
};

struct TopicInfo {
  std::string name;
  int instance = 0;
  std::vector<std::string> fields;  ///< flattened field names, in log order, `timestamp` included
  std::vector<std::string> units;   ///< per field; empty strings where the log gives none
  std::int64_t rows = 0;
  double first_time_s = 0.0, last_time_s = 0.0;  ///< of its timestamps (0 when rows == 0)
};

/// One topic's rows: columns[f][row] is field `fields[f]` of that row; time_s[row] its timestamp.
struct Topic {
  TopicInfo info;
  std::vector<double> time_s;
  std::vector<std::vector<double>> columns;

  /// The column of `field`, or nullptr when the topic has none of that name.
  const std::vector<double>* Column(std::string_view field) const;
};

struct Parameter {
  std::string name;
  double value = 0.0;                  ///< as logged (float32 or int32 widened exactly to double)
  std::optional<double> default_value; ///< where the log says (ULog `Q`, DataFlash PARM's Default)
  bool is_integer = false;
};

/// A parameter set after logging started (ULog `P` in the data section, a repeated DataFlash PARM).
struct ParameterChange {
  double time_s = 0.0;
  std::string name;
  double value = 0.0;
};

/// A logged string (ULog `L`/`C`, DataFlash MSG, ...). level: 0 emergency … 7 debug, -1 unknown.
struct LoggedMessage {
  double time_s = 0.0;
  int level = -1;
  std::optional<int> tag;
  std::string text;
};

struct Dropout {
  double time_s = 0.0;      ///< of the last timestamp before it
  double duration_s = 0.0;
};

struct LogSummary {
  std::string format;   ///< "ulog", "dataflash", "blackbox-csv"
  int version = 0;      ///< ULog's header version; 0 where the format has none
  double start_time_s = 0.0;  ///< ULog header timestamp; first timestamp otherwise
  double end_time_s = 0.0;    ///< the last timestamp of any message
  std::vector<TopicInfo> topics;                ///< sorted by name, then instance
  std::vector<Parameter> parameters;            ///< the values at the start, sorted by name
  std::vector<ParameterChange> parameter_changes;
  std::vector<LoggedMessage> messages;
  std::vector<Dropout> dropouts;
  std::map<std::string, std::string> info;      ///< ULog `I`/`M` (multi-part joined), header lines
  std::optional<std::uint64_t> truncated_at_byte;  ///< set when the last message is cut
  std::vector<std::string> warnings;            ///< one line each, for the caller to print
};

}  // namespace quadtune::logs
