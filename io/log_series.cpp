#include "io/log_series.hpp"

#include <algorithm>
#include <cmath>

namespace quadtune {

LogSeries TopicSeries(const logs::Topic& topic, const std::string& field) {
  LogSeries s;
  s.name = topic.info.name + (topic.info.instance > 0 ? "[" + std::to_string(topic.info.instance) + "]" : "") + "." + field;
  if (const std::vector<double>* column = topic.Column(field)) {
    s.time_s = topic.time_s;
    s.value = *column;
  }
  return s;
}

const logs::TopicInfo* FindLogTopic(const logs::LogSummary& summary, const std::string& name, int instance) {
  for (const logs::TopicInfo& t : summary.topics) {
    if (t.name == name && t.instance == instance && t.rows > 0) return &t;
  }
  return nullptr;
}

std::optional<double> LogParameter(const logs::LogSummary& summary, const std::string& name) {
  for (const logs::Parameter& p : summary.parameters) {
    if (p.name == name) return p.value;
  }
  return std::nullopt;
}

double MedianIntervalS(const std::vector<double>& time_s) {
  std::vector<double> dt;
  for (std::size_t i = 1; i < time_s.size(); ++i) {
    if (time_s[i] > time_s[i - 1]) dt.push_back(time_s[i] - time_s[i - 1]);
  }
  if (dt.empty()) return INFINITY;
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  return dt[dt.size() / 2];
}

}  // namespace quadtune
