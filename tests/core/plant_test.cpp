// The rigid-body plant against analytic solutions (docs/model.md §1.5–§1.6): hover equilibrium, free
// fall, torque-free rotation (with and without spinning rotors), the sign facts of §1.1 in motion,
// and the convergence order of the RK4 integrator.
#include <cmath>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/control_common.hpp"
#include "core/plant.hpp"
#include "tests/core/maneuvers.hpp"
#include "tests/core/paper_airframe.hpp"
#include "tests/core/report.hpp"

namespace quadtune {
namespace {

using Vector17 = Eigen::Matrix<double, 17, 1>;  // (p, v, q, ω, Ω) packed

Vector17 Pack(const PlantState& s) {
  Vector17 x;
  x << s.position_W_m, s.velocity_W_m_s, s.attitude_WB, s.rate_B_rad_s, s.rotor_speed_rad_s;
  return x;
}

// ---- hover ---------------------------------------------------------------------------------------

// At the exact hover speed F = m g and all torques cancel, so nothing may move. 1e-9 m over 10 s
// allows a residual acceleration of 2e-11 m/s² — far above round-off in c_T·4Ω_h² − m g (~1e-15
// relative) and far below any real modelling error (a thrust error of 1 ppm drifts 0.5 mm).
void ExpectHoverHolds(const Airframe& airframe) {
  Plant plant(airframe, 1e-3);
  plant.ResetToHover(Eigen::Vector3d(1.0, -2.0, 3.0));
  const Eigen::Vector4d hover = Eigen::Vector4d::Constant(airframe.HoverSpeed());
  double max_drift = 0.0;
  for (int k = 0; k < 10000; ++k) {
    plant.Step(hover);
    max_drift = std::max(max_drift, (plant.state().position_W_m - Eigen::Vector3d(1.0, -2.0, 3.0)).norm());
  }
  EXPECT_LT(max_drift, 1e-9);
  test::Report("hover_drift_m", max_drift, 1e-9);
  EXPECT_LT(plant.state().velocity_W_m_s.norm(), 1e-10);
  EXPECT_LT(plant.state().rate_B_rad_s.norm(), 1e-12);
  EXPECT_LT((plant.state().attitude_WB - Eigen::Vector4d(1, 0, 0, 0)).norm(), 1e-12);
  EXPECT_NEAR(plant.time_s(), 10.0, 1e-9);
}

TEST(PlantHover, IdealMotorsHoldPosition) { ExpectHoverHolds(test::PaperAirframe()); }
TEST(PlantHover, LaggedDelayedMotorsHoldPosition) { ExpectHoverHolds(test::PaperAirframe(0.02, 0.004)); }

// ---- free fall -------------------------------------------------------------------------------------

// Rotors stopped (ideal motors, Ω_min = 0, command 0): no force but gravity, so z(t) = z0 − g t²/2
// and v_z = −g t. RK4 integrates polynomials of degree ≤ 4 exactly, so the only error is round-off
// accumulated over the steps: ~1e-13 relative; 1e-9 leaves room while a wrong gravity sign, a
// missing factor ½ or a residual thrust would fail by orders of magnitude.
TEST(PlantFreeFall, FollowsParabola) {
  Airframe airframe = test::PaperAirframe();
  airframe.motor.speed_min_rad_s = 0.0;
  Plant plant(airframe, 1e-3);
  plant.ResetToHover(Eigen::Vector3d(0.0, 0.0, 0.0));
  const double g = airframe.gravity_m_s2;
  for (int k = 1; k <= 3000; ++k) {
    plant.Step(Eigen::Vector4d::Zero());
    const double t = plant.time_s();
    const PlantState& s = plant.state();
    ASSERT_NEAR(s.position_W_m.z(), -0.5 * g * t * t, 1e-9 * 0.5 * g * t * t) << "t = " << t;
    ASSERT_NEAR(s.velocity_W_m_s.z(), -g * t, 1e-9 * g * t) << "t = " << t;
    ASSERT_EQ(s.position_W_m.x(), 0.0);
    ASSERT_EQ(s.position_W_m.y(), 0.0);
    ASSERT_EQ(s.rotor_speed_rad_s, Eigen::Vector4d::Zero());
  }
}

// ---- torque-free rotation -------------------------------------------------------------------------

struct Invariants {
  Eigen::Vector3d momentum_W;  // R_WB (J ω + J_r Ω_r e3)
  double energy;               // ½ ωᵀ J ω (the rotors' own energy is constant at constant speed)
};

Invariants InvariantsOf(const PlantState& s, const Airframe& a) {
  const Eigen::Vector3d& w = s.rate_B_rad_s;
  const Eigen::Vector3d Jw = a.inertia_kg_m2.cwiseProduct(w);
  const Eigen::Vector3d rotor_momentum_B(0.0, 0.0, a.rotor_inertia_kg_m2 * NetRotorSpeed(a, s.rotor_speed_rad_s));
  return {RotationFromQuaternion(s.attitude_WB) * (Jw + rotor_momentum_B), 0.5 * w.dot(Jw)};
}

// Runs 10 s at 1 ms from `rate_B` with constant rotor speeds `rotors` and returns the worst relative
// drift of |H_W| components (relative to |H|) and of the energy.
std::pair<double, double> RotationDrift(const Airframe& airframe, const Eigen::Vector3d& rate_B,
                                        const Eigen::Vector4d& rotors) {
  Plant plant(airframe, 1e-3);
  PlantState s0;
  s0.rate_B_rad_s = rate_B;
  s0.rotor_speed_rad_s = rotors;
  plant.Reset(s0);
  const Invariants start = InvariantsOf(plant.state(), airframe);
  double momentum_drift = 0.0, energy_drift = 0.0;
  for (int k = 0; k < 10000; ++k) {
    plant.Step(rotors);
    const Invariants now = InvariantsOf(plant.state(), airframe);
    momentum_drift = std::max(momentum_drift, (now.momentum_W - start.momentum_W).norm() / start.momentum_W.norm());
    energy_drift = std::max(energy_drift, std::fabs(now.energy - start.energy) / start.energy);
  }
  return {momentum_drift, energy_drift};
}

// A free rigid body (no thrust: c_T = c_Q = 0, so no force or torque from the rotors; gravity acts on
// the translation only) conserves the world-frame angular momentum R J ω and the kinetic energy
// ½ωᵀJω. RK4's local error is ~(|ω| h)^5 ≈ (3e-3)^5 ≈ 2e-13 per step, ~1e-9 over 10^4 steps, so
// 1e-6 relative is a wide but meaningful bound: a sign error in ω × Jω, a transposed R or a wrong
// quaternion kinematics breaks conservation at order 1.
Airframe FreeBody(double rotor_inertia) {
  Airframe a = test::PaperAirframe();
  a.inertia_kg_m2 = Eigen::Vector3d(0.010, 0.020, 0.027);  // distinct principal moments
  a.thrust_coefficient_N_per_rad2_s2 = 0.0;
  a.torque_coefficient_Nm_per_rad2_s2 = 0.0;
  a.rotor_inertia_kg_m2 = rotor_inertia;
  return a;
}

TEST(PlantTorqueFree, ConservesMomentumAndEnergy) {
  const Airframe airframe = FreeBody(0.0);
  const auto [momentum, energy] = RotationDrift(airframe, Eigen::Vector3d(1.0, 0.2, 3.0), Eigen::Vector4d::Zero());
  EXPECT_LT(momentum, 1e-6);
  EXPECT_LT(energy, 1e-6);
  test::Report("momentum_drift", momentum, 1e-6);
  test::Report("energy_drift", energy, 1e-6);
}

// Spin mostly about the intermediate axis (y): unstable, the body tumbles (Dzhanibekov effect) a few
// times in 10 s, which exercises large attitude changes while both invariants must still hold.
TEST(PlantTorqueFree, IntermediateAxisTumbleConservesMomentumAndEnergy) {
  const Airframe airframe = FreeBody(0.0);
  Plant plant(airframe, 1e-3);
  PlantState s0;
  s0.rate_B_rad_s = Eigen::Vector3d(0.01, 3.0, 0.01);
  s0.rotor_speed_rad_s.setZero();
  plant.Reset(s0);
  double min_q = 3.0;
  for (int k = 0; k < 10000; ++k) {
    plant.Step(Eigen::Vector4d::Zero());
    min_q = std::min(min_q, plant.state().rate_B_rad_s.y());
  }
  EXPECT_LT(min_q, -2.0) << "the intermediate-axis spin should flip";
  const auto [momentum, energy] = RotationDrift(airframe, s0.rate_B_rad_s, Eigen::Vector4d::Zero());
  EXPECT_LT(momentum, 1e-6);
  EXPECT_LT(energy, 1e-6);
  test::Report("momentum_drift", momentum, 1e-6);
  test::Report("energy_drift", energy, 1e-6);
}

// With rotors spinning at constant speed (J_r Ω_r ≠ 0) the conserved momentum is the total one,
// R (J ω + J_r Ω_r e3): this fixes the sign of the gyroscopic term τ_gyro = −ω × (J_r Ω_r e3). It does
// no work (ω · (ω × h) = 0), so ½ωᵀJω is still conserved. Same error budget as above.
TEST(PlantTorqueFree, GyroscopicTermConservesTotalMomentum) {
  const Airframe airframe = FreeBody(6e-5);
  const Eigen::Vector4d rotors(100.0, 150.0, 500.0, 600.0);  // Ω_r = −100 − 150 + 500 + 600 = 850
  ASSERT_GT(std::fabs(NetRotorSpeed(airframe, rotors)), 800.0);
  const auto [momentum, energy] = RotationDrift(airframe, Eigen::Vector3d(1.0, 0.2, 3.0), rotors);
  EXPECT_LT(momentum, 1e-6);
  EXPECT_LT(energy, 1e-6);
  test::Report("momentum_drift", momentum, 1e-6);
  test::Report("energy_drift", energy, 1e-6);
  // Without the rotor momentum in H the "invariant" must visibly drift, so the test can tell.
  Plant plant(airframe, 1e-3);
  PlantState s0;
  s0.rate_B_rad_s = Eigen::Vector3d(1.0, 0.2, 3.0);
  s0.rotor_speed_rad_s = rotors;
  plant.Reset(s0);
  const auto body_only = [&](const PlantState& s) {
    return Eigen::Vector3d(RotationFromQuaternion(s.attitude_WB) * airframe.inertia_kg_m2.cwiseProduct(s.rate_B_rad_s));
  };
  const Eigen::Vector3d h0 = body_only(plant.state());
  for (int k = 0; k < 1000; ++k) plant.Step(rotors);
  EXPECT_GT((body_only(plant.state()) - h0).norm() / h0.norm(), 1e-3);
}

// ---- sign facts in motion (docs/model.md §1.1, docs/golden.md §6.3 auxiliary runs) -------------------------

// From hover, 0.3 s of a torque pattern (docs/golden.md §3 magnitudes, T_m 0.02, τ 0.004): a +τ_θ pattern
// gives θ > 0 and the vehicle accelerates to +x; +τ_φ gives φ > 0 and motion to −y; +τ_ψ gives ψ > 0.
// Only signs and monotonicity are checked here; the magnitudes are the golden test's business.
TEST(PlantSigns, TorquePatternsTurnAndAccelerateTheRightWay) {
  const Airframe airframe = test::GoldenAirframe();
  const double hover = airframe.HoverSpeed();
  struct Case {
    Eigen::Vector4d delta;
    int angle;  // 0 roll, 1 pitch, 2 yaw
  };
  const Case cases[] = {{15.0 * Eigen::Vector4d(-1, 1, 1, -1), 0},
                        {15.0 * Eigen::Vector4d(1, -1, 1, -1), 1},
                        {40.0 * Eigen::Vector4d(1, 1, -1, -1), 2}};
  for (const Case& c : cases) {
    Plant plant(airframe, 1e-3);
    double previous = 0.0;
    bool monotone = true;
    for (int k = 0; k < 300; ++k) {
      plant.Step(Eigen::Vector4d::Constant(hover) + c.delta);
      const EulerAngles e = EulerFromQuaternion(plant.state().attitude_WB);
      const double angle[] = {e.roll_rad, e.pitch_rad, e.yaw_rad};
      if (k >= 5) monotone = monotone && angle[c.angle] > previous;  // strictly once the motors respond
      previous = angle[c.angle];
      for (int other = 0; other < 3; ++other) {
        if (other != c.angle) {
          ASSERT_LT(std::fabs(angle[other]), 1e-12) << "angle " << other;
        }
      }
    }
    const PlantState& s = plant.state();
    EXPECT_TRUE(monotone) << "angle " << c.angle;
    EXPECT_GT(previous, 0.1) << "angle " << c.angle;
    if (c.angle == 0) {
      EXPECT_LT(s.velocity_W_m_s.y(), -0.1);  // φ > 0: thrust tilts to −y
    } else if (c.angle == 1) {
      EXPECT_GT(s.velocity_W_m_s.x(), 0.1);  // θ > 0: thrust tilts to +x
    } else {
      EXPECT_GT(s.velocity_W_m_s.z(), 0.0);  // Σ Ω² grows: climbs, no tilt
    }
  }
}

// ---- convergence order ------------------------------------------------------------------------------

// The first 1.5 s of the golden manoeuvre (roll and pitch patterns, T_m 0.02, τ 4 ms) with steps h,
// h/2, h/4 against a reference at h/16. Commands change on 4 ms boundaries and the delay is a whole
// number of steps for every h, so each run integrates the same piecewise-smooth ODE with the
// discontinuities on step boundaries: the global error of classical RK4 is C·h⁴, each halving divides
// it by 16. The reference's own error is 16⁻² of the h/4 run's, which biases the observed order by
// < 0.01. Observed orders in [3.5, 4.5] accept RK4 and reject a 2nd/3rd- or 5th-order scheme.
Vector17 RunManoeuvre(const Airframe& airframe, int steps_per_ms) {
  const double h = 1e-3 / steps_per_ms;
  Plant plant(airframe, h);
  const double hover = airframe.HoverSpeed();
  const long steps = 1500L * steps_per_ms;
  for (long k = 0; k < steps; ++k) {
    const long ms = k / steps_per_ms;
    plant.Step(Eigen::Vector4d::Constant(hover) + test::GoldenCommandOffset(ms - ms % 4));
  }
  return Pack(plant.state());
}

TEST(PlantIntegrator, Rk4ConvergesAtFourthOrder) {
  const Airframe airframe = test::GoldenAirframe();
  const Vector17 reference = RunManoeuvre(airframe, 16);
  double error[3];
  for (int i = 0; i < 3; ++i) {
    const Vector17 x = RunManoeuvre(airframe, 1 << i);
    // Scale each group so that no single unit dominates: m, m/s, 1, rad/s, rad/s / 100.
    Vector17 d = x - reference;
    d.segment<4>(13) /= 100.0;
    error[i] = d.lpNorm<Eigen::Infinity>();
  }
  const double order_1 = std::log2(error[0] / error[1]);
  const double order_2 = std::log2(error[1] / error[2]);
  EXPECT_GT(error[2], 1e-13) << "errors must stay above round-off for the order to mean anything";
  EXPECT_GE(order_1, 3.5);
  EXPECT_LE(order_1, 4.5);
  EXPECT_GE(order_2, 3.5);
  EXPECT_LE(order_2, 4.5);
  test::Report("error_h", error[0]);
  test::Report("error_h_2", error[1]);
  test::Report("error_h_4", error[2]);
  test::Report("order_h_to_h_2", order_1);
  test::Report("order_h_2_to_h_4", order_2);
}

}  // namespace
}  // namespace quadtune
