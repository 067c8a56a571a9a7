// Scenarios: what the vehicle is asked to do and in what world (docs/experiments.md §4.1).
//   step        hover, then ξ_d = start + amplitude from t = 0 (paper Fig. 8a–c: (1, 1, 1) m, 10 s)
//   sine        ξ_d = start + amplitude·sin(ω t) (Fig. 8d–f as resolved: 0.1·sin(t) m, 40 s)
//   waypoint    fly from (0, 0, 0) to (5, 5, 5) m in level-2 wind (2.5 m/s), 45 s (Fig. 11)
//   wind-hover  hold (0, 0, 2) m for 100 s in a fan wind 1.0 → 2.5 m/s at 40 s → 3.6 m/s at 90 s with
//               Dryden turbulence (Table 4)
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/control_common.hpp"
#include "core/environment.hpp"

namespace quadtune {

enum class ScenarioKind { kStep, kSine, kWaypoint, kHover };

struct Scenario {
  std::string name = "step";
  ScenarioKind kind = ScenarioKind::kStep;
  double duration_s = 10.0;
  Eigen::Vector3d start_W_m = Eigen::Vector3d::Zero();  ///< hover here at t = 0
  /// Step and waypoint: setpoint = start + amplitude. Sine: start + amplitude·sin(ω t). Hover: unused.
  Eigen::Vector3d amplitude_m = Eigen::Vector3d::Ones();
  Eigen::Vector3d angular_frequency_rad_s = Eigen::Vector3d::Ones();  ///< sine only
  double yaw_sp_rad = 0.0;
  double arrival_radius_m = 0.3;  ///< waypoint: "arrived" within this distance of the target
  EnvironmentParams environment{};
  /// Wind acts through drag; an airframe without drag coefficients gets these in this scenario
  /// (docs/model.md §1.5: RflySim's C_d = 0.055 N/(m/s)² at d_a = 0.05 m).
  std::optional<AeroModel> drag_if_none{};

  [[nodiscard]] Setpoint At(double time_s) const;
  /// Throws std::invalid_argument naming the field if a value is out of range.
  void Validate() const;
};

Scenario PaperStepScenario();
Scenario PaperSineScenario();
Scenario PaperWaypointScenario();
Scenario PaperWindHoverScenario();
/// "step", "sine", "waypoint" or "wind-hover"; throws std::invalid_argument listing the names otherwise.
Scenario ScenarioByName(const std::string& name);
std::vector<std::string> ScenarioNames();

/// The airframe a scenario flies: `airframe`, with the scenario's drag when it has none of its own.
Airframe AirframeForScenario(const Airframe& airframe, const Scenario& scenario);

}  // namespace quadtune
