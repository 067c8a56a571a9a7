// Tuning for the firmware that will fly the gains (docs/firmware.md §4): the search space a problem
// gets when it names PX4, ArduPilot or Betaflight, so that every point the optimiser can reach exports
// without --clamp. It is derived from the export conversions themselves (firmware/*_form), never
// from a second table of scale factors, so the search and the export cannot disagree:
//   - the firmware's shared parameters are tied (PX4's one MPC_XY_P for x and y, ArduPilot's PSC_VELXY_*);
//   - each searched gain's bounds are intersected with the firmware's documented ranges mapped back
//     through the conversion on the problem's airframe (the conversions are linear in each gain);
//   - a value the search does not move but the firmware cannot hold is moved to the nearest value it
//     can, and said; a value no gain changes (MPC_THR_HOVER from the airframe) is an error up front;
//   - the velocity loop flies the firmware's thrust form (px4, ardupilot), and the controller sees the
//     gyro through the firmware's gyro low-pass.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/cascade_controller.hpp"
#include "cost/problem.hpp"
#include "firmware/parameters.hpp"

namespace quadtune {

/// The plan `quadtune export --format <firmware>` makes of cascade gains on `airframe`, before the
/// ranges are enforced. Throws InputError (naming "gains") for gains the firmware cannot represent.
ExportPlan FirmwarePlan(Firmware firmware, const CascadeParams& gains, const Airframe& airframe);

/// The firmware's gyro low-pass, which the simulated controller sees the gyro through when tuning for
/// it: the parameter, its default, and how the simulator's filter stands for it.
struct FirmwareGyroFilter {
  const char* parameter;
  double default_cutoff_hz;
  const char* model;
};
FirmwareGyroFilter GyroFilterOf(Firmware firmware);

struct FirmwareSearch {
  Problem problem;                 ///< with the firmware's thrust form, ties, bounds, fixed values and filter
  std::vector<std::string> notes;  ///< what changed and why, one line each
};

/// The problem's search made to fit `problem.firmware` (kNone: returned unchanged). `gyro_cutoff_hz`:
/// the vehicle's gyro low-pass (< 0: the firmware's default; 0: off). Throws std::invalid_argument with
/// one line when the problem cannot be tuned for it: gains of another controller family, a tie that
/// contradicts the firmware's, or a parameter no searched gain moves outside the firmware's range.
FirmwareSearch SearchForFirmware(const Problem& problem, double gyro_cutoff_hz = -1.0);

/// The firmware's own defaults of the parameters export writes (PX4's and ArduPilot's parameter defaults
/// as core/px4_form_controller and core/ardupilot_form_controller fly them; Betaflight 4.4's PID defaults).
std::map<std::string, double, std::less<>> FirmwareDefaults(Firmware firmware);

/// `gains` with every gain set so that export's conversion on `airframe` gives `values` (firmware name
/// → value in the firmware's units): the inverse of the conversion, gain by gain (the firmware's shared
/// parameters set both axes). Values of parameters no single gain makes (MPC_THR_HOVER) are left out.
/// Returns one line per gain set ("rate_pid.roll.kp = 110.6 from MC_ROLLRATE_P 0.15"). Throws
/// std::invalid_argument naming the firmware parameter when its value gives a gain outside the gain's
/// valid range or not finite (a vehicle's 1e308).
std::vector<std::string> SetGainsFromFirmwareValues(Firmware firmware, CascadeParams& gains, const Airframe& airframe,
                                                    const std::map<std::string, double, std::less<>>& values);

/// The firmware's values of `gains`: every parameter of FirmwarePlan, for reports beside the SI gains.
std::vector<FirmwareParameter> FirmwareValues(Firmware firmware, const CascadeParams& gains, const Airframe& airframe);

}  // namespace quadtune
