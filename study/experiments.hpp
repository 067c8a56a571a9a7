// The paper's experiments flown for `quadtune compare` (docs/experiments.md §4.1): Fig. 8 step and sine in the
// idealised world, the Table 4 fan-wind hover and the Fig. 11 flight to (5, 5, 5) m in wind, and the
// loop margins of every controller. The wind tests need a wind-force calibration, because the paper's
// wind numbers come from real flights: see CalibrateWind.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "core/airframe.hpp"
#include "core/simulator.hpp"
#include "analysis/margins.hpp"
#include "cost/step_response.hpp"
#include "cost/position_series.hpp"
#include "cost/run.hpp"
#include "cost/scenario.hpp"

namespace quadtune {

/// The paper's column order: DCLIPID, cascade PID, conventional PID.
inline constexpr std::array<std::string_view, 3> kCompareFamilies{"dclipid", "cascade", "pid"};

struct CompareSettings {
  bool quick = false;              ///< fewer margin dwells (see CompareMarginOptions)
  SimulationOptions simulation{};  ///< physics rate and divergence limits (durations come from the scenarios)
  /// T_m given to an airframe with ideal motors in the wind tests (docs/experiments.md §4.1 item 3) [s].
  double wind_motor_time_constant_s = 0.02;
  double position_noise_m = 0.0;  ///< σ of the position sensor noise in the wind tests [m]
  /// The paper's cascade-PID level-1 max error along the wind (Table 4, x) that the calibration meets [m].
  double calibration_target_m = 0.12;
  int threads = 2;  ///< the experiments of the controllers run in parallel (results do not depend on it)
};

/// The sine-dwell settings of `compare`: MarginOptions' defaults, or in quick mode 8 dwells per loop,
/// one refinement pass and a position sweep from 0.2 rad/s (the full sweep starts at 0.05 rad/s).
MarginOptions CompareMarginOptions(const CompareSettings& settings);

struct CalibrationPoint {
  double drag_scale = 0.0;
  double max_error_m[3] = {NAN, NAN, NAN};  ///< cascade, level 1 (0-40 s), per axis
  bool diverged = false;
};

/// The wind-force calibration of docs/experiments.md §4.1 item 3: the drag model of the wind tests is scaled by
/// one factor s, found by a bracketing search in log s, until the cascade PID's level-1 (1 m/s) max
/// error along the wind (x) equals the paper's 0.12 m. All controllers then fly with that factor.
/// What s scales is the linear rotor drag d_xy, d_z (docs/environment.md §5.3: the dominant term of a rotor
/// craft at low speed, force ∝ airspeed), or the quadratic body drag when the model has no linear term.
struct WindCalibration {
  double drag_scale = 1.0;  ///< s
  /// The drag that s multiplies: the airframe's own, or (airframe without drag) DefaultWindDrag().
  AeroModel base_aero{};
  bool base_from_airframe = false;
  bool scales_linear = true;           ///< s multiplies the linear terms (else the quadratic one)
  double motor_time_constant_s = 0.0;  ///< T_m of the airframe flown in the wind tests [s]
  double position_noise_m = 0.0;
  double target_m = 0.12;
  double achieved_m[3] = {NAN, NAN, NAN};  ///< cascade level-1 max error per axis at s
  bool converged = false;                  ///< |achieved x − target| ≤ 0.5 % of the target
  std::vector<CalibrationPoint> trace{};   ///< every evaluation, in order

  /// base_aero with the scaled coefficients multiplied by s.
  [[nodiscard]] AeroModel CalibratedAero() const;
};

/// The drag the calibration starts from for an airframe without drag: linear rotor drag d_xy = 0.1 1/s,
/// d_z = 0.05 1/s (the low end of docs/environment.md §5.3's 0.2-0.5 1/s and 0-0.1 1/s) plus the scenarios'
/// quadratic body drag, RflySim's C_d·A/2·ρ = 0.055 N/(m/s)² with the aerodynamic centre 0.05 m up.
AeroModel DefaultWindDrag();

/// `airframe` as the wind tests fly it: T_m = `motor_time_constant_s` when its motors are ideal, and
/// `aero` as its drag.
Airframe WindAirframe(const Airframe& airframe, double motor_time_constant_s, const AeroModel& aero);

/// Throws std::invalid_argument if the cascade cannot be flown at all.
WindCalibration CalibrateWind(const Airframe& airframe, const ControllerParams& cascade, const CompareSettings& settings);

/// The paper's hover-in-wind scenario (Table 4) with the settings' sensor noise; `duration_s` cuts it.
Scenario CompareHoverScenario(const CompareSettings& settings, double duration_s = 100.0);
/// The paper's flight to (5, 5, 5) m in level-2 wind (Fig. 11) with the settings' sensor noise.
Scenario CompareWaypointScenario(const CompareSettings& settings);

/// Distance to the target from the first time the vehicle comes within the arrival radius to the end
/// of the flight (the paper's "error fluctuation upon arrival", Fig. 11); NaN when it never got there.
struct ArrivalBand {
  double first_arrival_s = NAN;  ///< first time within the arrival radius [s]
  double min_m = NAN, max_m = NAN, mean_m = NAN;
  double max_axis_error_m[3] = {NAN, NAN, NAN};  ///< max |ξ_i − target_i| over the same time
};

struct ExperimentRun {
  Scenario scenario{};
  ScenarioFigures figures{};
  PositionSeries series{};  ///< position and setpoint at 100 Hz (for the plots)
};

struct ControllerEntry {
  std::string family{};
  ControllerParams params{};
  std::string gains_file{};  ///< where the gains came from (or were written to)
};

struct ControllerResults {
  ControllerEntry controller{};
  ExperimentRun step{}, sine{}, hover{}, waypoint{};
  ArrivalBand band{};
  AxisMargins margins{};
  InnerLoopStepSet steps{};  ///< rate and attitude steps per body axis (cost/step_response)
};

/// Flies every experiment and measures the margins of every controller, on `airframe` (step, sine,
/// margins) and on WindAirframe(airframe, calibration) (hover, waypoint). The controllers run on
/// `settings.threads` threads; results do not depend on the thread count.
std::vector<ControllerResults> RunComparison(const Airframe& airframe, const std::vector<ControllerEntry>& controllers,
                                             const WindCalibration& calibration, const CompareSettings& settings);

}  // namespace quadtune
