// The conversion from the simulator's cascade gains to ArduPilot Copter's forms (`quadtune export
// --format ardupilot`). ArduPilot's rate PIDs (AC_PID) output a roll/pitch/yaw "motor input" that
// AP_MotorsMatrix adds to each motor's normalised thrust with factors scaled to ±0.5; with G the physical
// torque of one unit of input (ArduPilotMotors, from the rotor geometry, c_T and Ω_max) one unit is an
// angular acceleration A = G/J, and every rate gain is the simulator's divided by A. The position and
// velocity loops carry over (cm and cm/s in ArduPilot, the same ratios); the vertical acceleration loop
// gets the simulator's exact thrust mapping as its feed-forward, PSC_ACCZ_FF = 10·MOT_THST_HOVER/g
// (d% per cm/s²), with PSC_ACCZ_P/I at ArduPilot's tuning guide values (MOT_THST_HOVER, 2×) acting only
// on model error.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "firmware/round_trip_check.hpp"
#include "firmware/parameters.hpp"
#include "core/airframe.hpp"
#include "core/ardupilot_form_controller.hpp"
#include "core/cascade_controller.hpp"

namespace quadtune {

/// One row of the ArduPilot parameter table (documented ranges from the @Range comments of
/// AC_AttitudeControl_Multi.cpp, AC_AttitudeControl.cpp, AC_PosControl.cpp, AP_MotorsMulticopter.cpp).
struct ArduPilotParameterSpec {
  const char* name;
  ParameterType type;
  double min, max;
  const char* unit;
  double (*get)(const ArduPilotParameters&);  ///< in the file's units (cm/s², centidegrees)
  void (*set)(ArduPilotParameters&, double);
};
const std::vector<ArduPilotParameterSpec>& ArduPilotTable();

struct ArduPilotConversion {
  ArduPilotParameters params;
  ExportPlan plan;
};

/// Throws UnrepresentableGains (firmware/parameters.hpp) for gains ArduPilot cannot represent (x ≠ y).
ArduPilotConversion ConvertToArduPilot(const CascadeParams& gains, const Airframe& airframe);

/// The check of export_check.hpp for the values of `plan` (after range enforcement): ArduPilot's form
/// from those values against the cascade with `gains` (in its velocity_pid.thrust_form).
StepComparison ArduPilotCheck(const ExportPlan& plan, const CascadeParams& gains, const Airframe& airframe);

ArduPilotParameters ArduPilotParametersFromValues(const std::map<std::string, double, std::less<>>& values);

}  // namespace quadtune
