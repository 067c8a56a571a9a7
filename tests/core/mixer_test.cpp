// The mixer derived from rotor geometry (docs/model.md §1.4): the paper's matrix for the square X, exact
// inversion for any invertible layout, the physics τ = Σ r_i × f_i + reaction torques, clamping, and
// rejection of a degenerate layout.
#include <cmath>
#include <random>
#include <stdexcept>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/airframe.hpp"
#include "core/mixer.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

// Uniform in [lo, hi) from the raw engine output (the standard distributions are not portable).
double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

TEST(Mixer, SquareXEqualsTheSpecifiedMatrixExactly) {
  const Airframe a = test::PaperAirframe();
  const double cT = a.thrust_coefficient_N_per_rad2_s2, cQ = a.torque_coefficient_Nm_per_rad2_s2;
  const double L = 0.2 * std::sin(M_PI / 4.0);
  Eigen::Matrix4d expected;
  expected << cT, cT, cT, cT,             // F
      -L * cT, L * cT, L * cT, -L * cT,   // τ_φ, paper Eq. 8
      L * cT, -L * cT, L * cT, -L * cT,   // τ_θ, paper Eq. 9
      cQ, cQ, -cQ, -cQ;                   // τ_ψ
  // Same products of the same doubles: equal to the last bit.
  EXPECT_EQ(Mixer(a).matrix(), expected);
}

// The physics the mixer must encode, computed independently: rotor i at r_i pushes f_i = c_T Ω_i² e3,
// giving τ = Σ r_i × f_i, and its drag reacts with −s_i c_Q Ω_i² e3 (a CW rotor, s = −1, yaws the
// body CCW).
Wrench WrenchFromPhysics(const Airframe& a, const Eigen::Vector4d& speed_squared) {
  Wrench w;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d f(0.0, 0.0, a.thrust_coefficient_N_per_rad2_s2 * speed_squared[i]);
    w.thrust_N += f.z();
    w.torque_B_Nm += a.rotors[i].position_B_m.cross(f);
    w.torque_B_Nm.z() -= a.rotors[i].spin_direction * a.torque_coefficient_Nm_per_rad2_s2 * speed_squared[i];
  }
  return w;
}

Airframe StretchedX() {
  Airframe a = test::PaperAirframe();
  a.rotors[0].position_B_m = Eigen::Vector3d(-0.12, -0.15, 0.0);  // rear-right, short arm
  a.rotors[1].position_B_m = Eigen::Vector3d(+0.21, +0.18, 0.0);  // front-left, long arm
  a.rotors[2].position_B_m = Eigen::Vector3d(-0.12, +0.15, 0.0);  // rear-left, short arm
  a.rotors[3].position_B_m = Eigen::Vector3d(+0.21, -0.18, 0.0);  // front-right, long arm
  return a;
}

// Round trips are exact up to the conditioning of the matrix: cond (rows scaled) is ~1 for the
// square X and a few for the stretched X, so relative errors stay within ~10 ulps; 1e-12 of the
// vector's scale leaves a margin of ~1000 while any wrong entry errs at order 1.
void ExpectRoundTrips(const Airframe& a) {
  const Mixer mixer(a);
  std::mt19937_64 rng(42);
  for (int n = 0; n < 200; ++n) {
    Eigen::Vector4d squared;
    for (int i = 0; i < 4; ++i) squared[i] = Uniform(rng, 0.0, 640000.0);
    const Wrench w = mixer.Forward(squared);
    const Wrench physics = WrenchFromPhysics(a, squared);
    EXPECT_NEAR(w.thrust_N, physics.thrust_N, 1e-12 * physics.thrust_N);
    EXPECT_LT((w.torque_B_Nm - physics.torque_B_Nm).norm(), 1e-12 * physics.thrust_N);
    EXPECT_LT((mixer.InverseSquared(w) - squared).lpNorm<Eigen::Infinity>(), 1e-12 * 640000.0);

    const Wrench target{Uniform(rng, 0.0, 80.0),
                        Eigen::Vector3d(Uniform(rng, -2, 2), Uniform(rng, -2, 2), Uniform(rng, -0.2, 0.2))};
    const Wrench back = mixer.Forward(mixer.InverseSquared(target));
    EXPECT_NEAR(back.thrust_N, target.thrust_N, 1e-12 * 80.0);
    EXPECT_LT((back.torque_B_Nm - target.torque_B_Nm).lpNorm<Eigen::Infinity>(), 1e-12 * 80.0);
  }
}

TEST(Mixer, SquareXRoundTripsAndMatchesPhysics) { ExpectRoundTrips(test::PaperAirframe()); }
TEST(Mixer, StretchedXRoundTripsAndMatchesPhysics) {
  const Airframe a = StretchedX();
  EXPECT_NO_THROW(a.Validate());
  ExpectRoundTrips(a);
}

// The square X's inverse in closed form (docs/model.md §1.4): the rows are orthogonal, so
// Ω_i² = F/(4c_T) + s_φ,i τ_φ/(4Lc_T) + s_θ,i τ_θ/(4Lc_T) + s_ψ,i τ_ψ/(4c_Q).
TEST(Mixer, SquareXInverseIsTheClosedForm) {
  const Airframe a = test::PaperAirframe();
  const double cT = a.thrust_coefficient_N_per_rad2_s2, cQ = a.torque_coefficient_Nm_per_rad2_s2;
  const double L = 0.2 * std::sin(M_PI / 4.0);
  const Eigen::Vector4d s_roll(-1, 1, 1, -1), s_pitch(1, -1, 1, -1), s_yaw(1, 1, -1, -1);
  const Wrench w{20.0, Eigen::Vector3d(0.3, -0.2, 0.05)};
  const Eigen::Vector4d expected = Eigen::Vector4d::Constant(w.thrust_N / (4 * cT)) +
                                   s_roll * w.torque_B_Nm.x() / (4 * L * cT) +
                                   s_pitch * w.torque_B_Nm.y() / (4 * L * cT) + s_yaw * w.torque_B_Nm.z() / (4 * cQ);
  EXPECT_LT((Mixer(a).InverseSquared(w) - expected).lpNorm<Eigen::Infinity>(), 1e-12 * expected.norm());
}

TEST(Mixer, AllocateClampsToTheSpeedLimits) {
  Airframe a = test::PaperAirframe();
  a.motor.speed_min_rad_s = 50.0;
  const Mixer mixer(a);
  // Inside the limits: Allocate is the square root of the exact inverse.
  const Wrench hover{a.mass_kg * a.gravity_m_s2, Eigen::Vector3d(0.1, -0.1, 0.01)};
  const Eigen::Vector4d speeds = mixer.Allocate(hover);
  EXPECT_LT((speeds.cwiseProduct(speeds) - mixer.InverseSquared(hover)).norm(), 1e-9);
  // A huge roll torque drives two rotors past Ω_max and two below Ω_min.
  const Eigen::Vector4d saturated = mixer.Allocate({a.mass_kg * a.gravity_m_s2, Eigen::Vector3d(50.0, 0.0, 0.0)});
  EXPECT_EQ(saturated, Eigen::Vector4d(50.0, 800.0, 800.0, 50.0));  // s_φ = (−1, 1, 1, −1)
  // Negative collective thrust: everything at Ω_min.
  EXPECT_EQ(mixer.Allocate({-100.0, Eigen::Vector3d::Zero()}), Eigen::Vector4d::Constant(50.0));
}

// Saturation priority: yaw is given up first, then collective thrust, so that roll and pitch torques
// survive (checked through the forward mixer on the allocated speeds).
TEST(Mixer, SaturationGivesUpYawThenThrustBeforeRollAndPitch) {
  const Airframe a = test::PaperAirframe();
  const Mixer mixer(a);
  auto wrench_of = [&](const Eigen::Vector4d& speed) { return mixer.Forward(speed.cwiseProduct(speed)); };
  const double hover_N = a.mass_kg * a.gravity_m_s2;
  // Yaw demand beyond what fits beside a roll/pitch demand: roll and pitch and thrust exact, yaw reduced.
  const Wrench yaw_heavy{hover_N, Eigen::Vector3d(0.5, -0.3, 2.0)};
  ASSERT_GT(mixer.InverseSquared(yaw_heavy).maxCoeff(), 800.0 * 800.0);
  const Wrench got = wrench_of(mixer.Allocate(yaw_heavy));
  EXPECT_NEAR(got.thrust_N, hover_N, 1e-9);
  EXPECT_NEAR(got.torque_B_Nm.x(), 0.5, 1e-9);
  EXPECT_NEAR(got.torque_B_Nm.y(), -0.3, 1e-9);
  EXPECT_GT(got.torque_B_Nm.z(), 0.0);
  EXPECT_LT(got.torque_B_Nm.z(), 2.0);
  // Yaw is scaled exactly until one rotor reaches a limit (here Ω_min = 0 on the slowed pair).
  const Eigen::Vector4d speeds = mixer.Allocate(yaw_heavy);
  EXPECT_TRUE(std::fabs(speeds.minCoeff()) < 1e-6 || std::fabs(speeds.maxCoeff() - 800.0) < 1e-9) << speeds.transpose();
  // Full thrust with a roll demand: thrust is lowered so that the roll torque is kept.
  const double max_N = 4.0 * a.thrust_coefficient_N_per_rad2_s2 * 800.0 * 800.0;
  const Wrench full{max_N, Eigen::Vector3d(1.0, 0.0, 0.0)};
  const Wrench kept = wrench_of(mixer.Allocate(full));
  EXPECT_NEAR(kept.torque_B_Nm.x(), 1.0, 1e-9);
  EXPECT_LT(kept.thrust_N, max_N);
}

TEST(Mixer, CoincidentRotorsAreRejected) {
  Airframe a = test::PaperAirframe();
  for (Rotor& r : a.rotors) r.position_B_m = Eigen::Vector3d(0.05, 0.05, 0.0);  // all at one point
  EXPECT_FALSE(Mixer(a).IsInvertible());
  try {
    a.Validate();
    FAIL() << "Validate() accepted four rotors at one point";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rotors"), std::string::npos) << e.what();
  }
  // Same spin on all four: no yaw authority.
  Airframe same_spin = test::PaperAirframe();
  for (Rotor& r : same_spin.rotors) r.spin_direction = 1;
  EXPECT_FALSE(Mixer(same_spin).IsInvertible());
  EXPECT_THROW(same_spin.Validate(), std::invalid_argument);
  EXPECT_TRUE(Mixer(test::PaperAirframe()).IsInvertible());
}

}  // namespace
}  // namespace quadtune
