// The check every PX4 and ArduPilot export carries: the simulator's cascade and a firmware-form
// controller (core/px4_form_controller, core/ardupilot_form_controller) built from the exported values,
// each flying the same 1 m step from hover on the airframe, ideal sensors, no wind; the largest position
// difference between the two runs is how far the firmware's own form is from what was tuned.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/cascade_controller.hpp"
#include "core/plant.hpp"
#include "core/simulator.hpp"

namespace quadtune {

struct StepComparison {
  Eigen::Vector3d max_difference_m = Eigen::Vector3d::Zero();  ///< per axis, over the run
  double max_m = 0.0;                                          ///< the largest of the three
  double at_s = 0.0;                                           ///< when the largest occurred
  bool diverged = false;                                       ///< either run diverged
};

/// Flies `controller` from hover at the origin to `step_m` for `duration_s` and returns the positions.
template <class Controller>
std::vector<Eigen::Vector3d> StepPositions(const Airframe& airframe, Controller& controller,
                                           const Eigen::Vector3d& step_m, double duration_s, bool* diverged) {
  Plant plant(airframe, 1e-3);
  plant.ResetToHover(Eigen::Vector3d::Zero());
  SimulationOptions options;
  options.duration_s = duration_s;
  Setpoint setpoint;
  setpoint.position_W_m = step_m;
  std::vector<Eigen::Vector3d> positions;
  const SimulationResult result = Simulate(
      plant, controller, [&](double) { return setpoint; }, options,
      [&](const Sample& s) { positions.push_back(s.state.position_W_m); });
  if (result.diverged()) *diverged = true;
  return positions;
}

/// The cascade with `gains` against `firmware_form`, both on `airframe`.
template <class FirmwareForm>
StepComparison CompareStep(const Airframe& airframe, const CascadeParams& gains, FirmwareForm& firmware_form,
                           const Eigen::Vector3d& step_m = Eigen::Vector3d(1.0, 1.0, 1.0), double duration_s = 10.0) {
  StepComparison c;
  CascadeController cascade(airframe, gains);
  const std::vector<Eigen::Vector3d> a = StepPositions(airframe, cascade, step_m, duration_s, &c.diverged);
  const std::vector<Eigen::Vector3d> b = StepPositions(airframe, firmware_form, step_m, duration_s, &c.diverged);
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d d = (a[k] - b[k]).cwiseAbs();
    c.max_difference_m = c.max_difference_m.cwiseMax(d);
    if (d.maxCoeff() > c.max_m) {
      c.max_m = d.maxCoeff();
      c.at_s = static_cast<double>(k) * 1e-3;
    }
  }
  return c;
}

}  // namespace quadtune
