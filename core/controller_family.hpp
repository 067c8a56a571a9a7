// The three controller families (conventional PID, cascade PID, DCLIPID) as one variant of their
// parameters, and building the controller a variant holds.
#pragma once

#include <string>
#include <type_traits>
#include <variant>

#include "core/airframe.hpp"
#include "core/cascade_controller.hpp"
#include "core/dclipid_controller.hpp"
#include "core/pid_controller.hpp"

namespace quadtune {

/// The parameters of one controller family; the family is the alternative held.
using ControllerParams = std::variant<PidControllerParams, CascadeParams, DclipidParams>;

/// "pid", "cascade" or "dclipid".
std::string FamilyName(const ControllerParams& params);
/// Default parameters of a family by name; throws std::invalid_argument for an unknown name.
ControllerParams DefaultParams(const std::string& family);

/// Builds the controller of `params` for `controller_model` and calls `run(controller)`.
template <class Run>
auto WithController(const Airframe& controller_model, const ControllerParams& params, Run&& run) {
  return std::visit(
      [&](const auto& p) {
        using P = std::decay_t<decltype(p)>;
        using C = std::conditional_t<std::is_same_v<P, CascadeParams>, CascadeController,
                                     std::conditional_t<std::is_same_v<P, DclipidParams>, DclipidController,
                                                        PidController>>;
        C controller(controller_model, p);
        return run(controller);
      },
      params);
}

}  // namespace quadtune
