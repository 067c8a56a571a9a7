// The conversion from the simulator's cascade gains to PX4's forms (`quadtune export --format px4`).
// The simulator's rate PID outputs an angular acceleration u [rad/s²] that corrected Eq. 20 and the exact
// mixer inverse turn into torque; PX4's rate controller outputs a normalised torque that its allocator
// turns into normalised motor thrusts. With G the physical torque of one unit of normalised torque
// (Px4Allocation, from the rotor geometry, c_T and Ω_max) and J the inertia, one unit is an angular
// acceleration A = G/J, so every PX4 rate gain is the simulator gain divided by A (MC_*RATE_K = 1, the
// parallel form). The velocity loops of both output an acceleration [m/s²], so their gains carry over;
// PX4 normalises thrust with MPC_THR_HOVER = m·g / (thrust of one unit of collective).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "firmware/round_trip_check.hpp"
#include "firmware/parameters.hpp"
#include "core/airframe.hpp"
#include "core/cascade_controller.hpp"
#include "core/px4_form_controller.hpp"

namespace quadtune {

/// One row of the PX4 parameter table: the name, the stored type, the documented range (PX4's
/// parameter yaml files, see docs/firmware.md §1.2), the unit, and the Px4Parameters field it sets
/// (in the file's units: degrees for MPC_TILTMAX_AIR, 0/1 for MPC_ACC_DECOUPLE).
struct Px4ParameterSpec {
  const char* name;
  ParameterType type;
  double min, max;
  const char* unit;
  double (*get)(const Px4Parameters&);
  void (*set)(Px4Parameters&, double);
};
/// Every parameter `export --format px4` writes, in write order.
const std::vector<Px4ParameterSpec>& Px4Table();

struct Px4Conversion {
  Px4Parameters params;  ///< the converted values (before range enforcement)
  ExportPlan plan;       ///< the same values as PX4 parameters, with derivations and header notes
};

/// Converts cascade gains for `airframe`. Throws UnrepresentableGains (firmware/parameters.hpp) for gains PX4
/// cannot represent (e.g. different x and y position or velocity gains: PX4 has one MPC_XY_* for both).
Px4Conversion ConvertToPx4(const CascadeParams& gains, const Airframe& airframe);

/// The values of `plan` by name (file units), e.g. to build the form controller from what is written.
std::map<std::string, double, std::less<>> PlanValues(const ExportPlan& plan);

/// "Check (...): largest position difference …" for a comparison (or that a run diverged).
std::string CheckLine(const StepComparison& comparison, const char* form);

/// The check of export_check.hpp for the values of `plan` (after range enforcement): PX4's form from
/// those values against the cascade with `gains` (in its velocity_pid.thrust_form).
StepComparison Px4Check(const ExportPlan& plan, const CascadeParams& gains, const Airframe& airframe);

/// PX4's defaults with the named parameters set (file units); names not in Px4Table() are ignored.
Px4Parameters Px4ParametersFromValues(const std::map<std::string, double, std::less<>>& values);

}  // namespace quadtune
