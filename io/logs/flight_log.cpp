#include "io/logs/flight_log.hpp"

#include <algorithm>

namespace quadtune::logs {

const std::vector<double>* Topic::Column(std::string_view field) const {
  const auto it = std::find(info.fields.begin(), info.fields.end(), field);
  if (it == info.fields.end()) return nullptr;
  return &columns[static_cast<std::size_t>(it - info.fields.begin())];
}

}  // namespace quadtune::logs
