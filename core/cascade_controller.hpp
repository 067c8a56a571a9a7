// PX4-structured cascade PID (docs/controllers.md §2.1–§2.7, the paper's "cascade PID" baseline):
//   position P → velocity PID → acceleration → thrust + (φ_sp, θ_sp) → attitude P → Euler→body
//   → body-rate PID (derivative on measurement) → corrected Eq. 20 → mixer⁻¹ → Ω_cmd.
// The loop schedule, the position law and the velocity loop are here; the attitude loop, the rate loop and
// the allocation are those of velocity_pid.thrust_form, each form a unit of its own:
// core/cascade_paper_form.hpp, core/cascade_px4_form.hpp, core/cascade_ardupilot_form.hpp.
#pragma once

#include <variant>

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/cascade_ardupilot_form.hpp"
#include "core/cascade_paper_form.hpp"
#include "core/cascade_params.hpp"
#include "core/cascade_px4_form.hpp"
#include "core/control_common.hpp"
#include "core/velocity_loop.hpp"

namespace quadtune {

class CascadeController {
 public:
  static constexpr const char* kFamily = "cascade";

  /// Throws std::invalid_argument if a parameter is out of range. `airframe` must outlive this.
  CascadeController(const Airframe& airframe, const CascadeParams& params);

  /// One update of the innermost (rate) loop; the outer loops run at their own rates.
  /// @return rotor speed commands Ω_cmd [rad/s]
  Eigen::Vector4d Update(const PlantState& state, const Setpoint& setpoint, const LoopInjection& injection = {});
  void Reset();

  [[nodiscard]] double update_rate_hz() const { return params_.loop_rates_hz.rate_hz; }
  [[nodiscard]] const ControllerTelemetry& telemetry() const { return telemetry_; }

 private:
  using InnerLoops = std::variant<CascadePaperForm, CascadePx4Form, CascadeArduPilotForm>;
  static InnerLoops InnerLoopsOfForm(const Airframe& airframe, const CascadeParams& params);

  const Airframe& airframe_;
  CascadeParams params_;
  CascadeSchedule schedule_;
  InnerLoops inner_loops_;
  VelocityLoop velocity_loop_;
  long tick_ = 0;
  ThrustAndTilt thrust_and_tilt_{};
  ControllerTelemetry telemetry_{};
};

}  // namespace quadtune
