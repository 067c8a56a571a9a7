// Small helpers on a flight log read by io/logs/, shared by the readers that turn its topics into the
// signals of an identification (log_motors: motor commands and rotor speeds; log_vehicle: the whole
// vehicle): a topic's field as a named time series, a topic or a parameter by name, the median interval.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "io/logs/flight_log.hpp"

namespace quadtune {

/// One logged signal: a field of a topic with the topic's timestamps.
struct LogSeries {
  std::string name;  ///< e.g. "esc_status.esc[0].esc_rpm", "ESC[1].RPM"
  std::vector<double> time_s, value;
};

/// `field` of `topic` named "topic[instance].field" (no "[0]"); time_s and value are empty when the topic
/// has no such field.
[[nodiscard]] LogSeries TopicSeries(const logs::Topic& topic, const std::string& field);

/// The topic `name` with that instance and at least one row, or nullptr.
[[nodiscard]] const logs::TopicInfo* FindLogTopic(const logs::LogSummary& summary, const std::string& name,
                                                  int instance);

/// The value of a parameter at the start of the log, if the log has it.
[[nodiscard]] std::optional<double> LogParameter(const logs::LogSummary& summary, const std::string& name);

/// The median of the positive intervals between successive times (INFINITY when there are none).
[[nodiscard]] double MedianIntervalS(const std::vector<double>& time_s);

}  // namespace quadtune
