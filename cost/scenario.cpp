#include "cost/scenario.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace quadtune {

Setpoint Scenario::At(double t) const {
  Setpoint sp;
  sp.yaw_rad = yaw_sp_rad;
  switch (kind) {
    case ScenarioKind::kStep:
    case ScenarioKind::kWaypoint: sp.position_W_m = start_W_m + amplitude_m; break;
    case ScenarioKind::kHover: sp.position_W_m = start_W_m; break;
    case ScenarioKind::kSine: {
      // Axes of one frequency share sin ωt (the same bits, fewer calls).
      double omega = std::numeric_limits<double>::quiet_NaN(), sin_omega_t = 0.0;
      for (int i = 0; i < 3; ++i) {
        if (!(angular_frequency_rad_s[i] == omega)) {
          omega = angular_frequency_rad_s[i];
          sin_omega_t = std::sin(omega * t);
        }
        sp.position_W_m[i] = start_W_m[i] + amplitude_m[i] * sin_omega_t;
      }
      break;
    }
  }
  return sp;
}

void Scenario::Validate() const {
  const std::string where = "scenario " + name + ": ";
  if (!(std::isfinite(duration_s) && duration_s > 0.0 && duration_s <= 3600.0)) {
    throw std::invalid_argument(where + "duration_s: expected a value in (0, 3600], found " + std::to_string(duration_s));
  }
  if (!start_W_m.allFinite() || !amplitude_m.allFinite() || !angular_frequency_rad_s.allFinite()) {
    throw std::invalid_argument(where + "expected finite start, amplitude and frequency");
  }
  if (kind == ScenarioKind::kSine && (angular_frequency_rad_s.array() <= 0.0).any()) {
    throw std::invalid_argument(where + "angular_frequency_rad_s: expected positive values");
  }
  if (kind == ScenarioKind::kWaypoint && !(arrival_radius_m > 0.0)) {
    throw std::invalid_argument(where + "arrival_radius_m: expected a positive radius");
  }
  environment.wind.Validate();
}

Scenario PaperStepScenario() { return Scenario{}; }

Scenario PaperSineScenario() {
  Scenario s;
  s.name = "sine";
  s.kind = ScenarioKind::kSine;
  s.duration_s = 40.0;
  s.amplitude_m = Eigen::Vector3d::Constant(0.1);
  return s;
}

namespace {
// RflySim's C_d with a milder aerodynamic-centre offset (docs/model.md §1.5).
AeroModel PaperWindDrag() { return AeroModel{.quadratic_drag_N_per_m2_s2 = 0.055, .centre_offset_m = 0.05}; }
}  // namespace

Scenario PaperWaypointScenario() {
  Scenario s;
  s.name = "waypoint";
  s.kind = ScenarioKind::kWaypoint;
  s.duration_s = 45.0;
  s.amplitude_m = Eigen::Vector3d::Constant(5.0);
  s.environment.wind.mean = {{0.0, Eigen::Vector3d(2.5, 0.0, 0.0)}};  // level 2
  s.environment.wind.turbulence = {.enabled = true, .altitude_m = 3.0};
  s.drag_if_none = PaperWindDrag();
  return s;
}

Scenario PaperWindHoverScenario() {
  Scenario s;
  s.name = "wind-hover";
  s.kind = ScenarioKind::kHover;
  s.duration_s = 100.0;
  s.start_W_m = Eigen::Vector3d(0.0, 0.0, 2.0);
  s.environment.wind.mean = {{0.0, Eigen::Vector3d(1.0, 0.0, 0.0)},
                             {40.0, Eigen::Vector3d(2.5, 0.0, 0.0)},
                             {90.0, Eigen::Vector3d(3.6, 0.0, 0.0)}};
  s.environment.wind.turbulence = {.enabled = true, .altitude_m = 2.0};
  s.drag_if_none = PaperWindDrag();
  return s;
}

std::vector<std::string> ScenarioNames() { return {"step", "sine", "waypoint", "wind-hover"}; }

Scenario ScenarioByName(const std::string& name) {
  if (name == "step") return PaperStepScenario();
  if (name == "sine") return PaperSineScenario();
  if (name == "waypoint") return PaperWaypointScenario();
  if (name == "wind-hover") return PaperWindHoverScenario();
  throw std::invalid_argument("unknown scenario '" + name + "'; expected one of: step, sine, waypoint, wind-hover");
}

Airframe AirframeForScenario(const Airframe& airframe, const Scenario& scenario) {
  Airframe flown = airframe;
  if (!airframe.aero.HasDrag() && scenario.drag_if_none) flown.aero = *scenario.drag_if_none;
  return flown;
}

}  // namespace quadtune
