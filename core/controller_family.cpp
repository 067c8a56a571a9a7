#include "core/controller_family.hpp"

#include <stdexcept>

namespace quadtune {

std::string FamilyName(const ControllerParams& params) {
  return std::visit(
      [](const auto& p) -> std::string {
        using P = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<P, CascadeParams>) return CascadeController::kFamily;
        else if constexpr (std::is_same_v<P, DclipidParams>) return DclipidController::kFamily;
        else return PidController::kFamily;
      },
      params);
}

ControllerParams DefaultParams(const std::string& family) {
  if (family == "pid") return PidControllerParams{};
  if (family == "cascade") return CascadeParams{};
  if (family == "dclipid") return DclipidParams{};
  throw std::invalid_argument("unknown controller family '" + family + "'; expected pid, cascade or dclipid");
}

}  // namespace quadtune
