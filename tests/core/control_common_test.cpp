// Rotations and Euler angles (docs/model.md §1.1): R_WB(q) of paper Eq. 1 equals Rz(ψ)Ry(θ)Rx(φ), the
// extraction inverts it, the body-rate map inverts the Euler-rate kinematics, angle wrapping, and the
// sign facts θ > 0 → thrust to +x, φ > 0 → thrust to −y. Also the two controller helpers that are
// pure geometry/physics: thrust and tilt from a wanted acceleration (§2.4), torque from a wanted
// angular acceleration (corrected Eq. 20, §2.6).
#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/control_common.hpp"
#include "core/plant.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Eigen::Matrix3d Ry(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Eigen::Matrix3d Rz(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

// Hamilton product, scalar first.
Eigen::Vector4d Multiply(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],  //
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],  //
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],  //
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

// q = q_z(ψ) ⊗ q_y(θ) ⊗ q_x(φ): the quaternion of Rz(ψ)Ry(θ)Rx(φ), built from axis-angle rotations.
Eigen::Vector4d QuaternionFromEuler(double roll, double pitch, double yaw) {
  const Eigen::Vector4d qx(std::cos(roll / 2), std::sin(roll / 2), 0, 0);
  const Eigen::Vector4d qy(std::cos(pitch / 2), 0, std::sin(pitch / 2), 0);
  const Eigen::Vector4d qz(std::cos(yaw / 2), 0, 0, std::sin(yaw / 2));
  return Multiply(qz, Multiply(qy, qx));
}

// Elementary rotations and products of unit quaternions in double: every entry within a few ulps of
// 1, so 1e-14 is ~50 ulps. Angles come back through atan2/asin; asin amplifies by 1/cos θ ≤ 14.1 for
// |θ| < 1.5, hence 1e-12 for them.
TEST(Rotation, QuaternionMatrixIsZyxEulerAndExtractionInvertsIt) {
  std::mt19937_64 rng(7);
  for (int n = 0; n < 1000; ++n) {
    const double roll = Uniform(rng, -M_PI, M_PI), pitch = Uniform(rng, -1.5, 1.5), yaw = Uniform(rng, -M_PI, M_PI);
    const Eigen::Vector4d q = QuaternionFromEuler(roll, pitch, yaw);
    const Eigen::Matrix3d R = RotationFromQuaternion(q);
    ASSERT_LT((R - Rz(yaw) * Ry(pitch) * Rx(roll)).lpNorm<Eigen::Infinity>(), 1e-14);
    ASSERT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).lpNorm<Eigen::Infinity>(), 1e-14);
    ASSERT_NEAR(R.determinant(), 1.0, 1e-14);

    const EulerAngles e = EulerFromQuaternion(q);
    ASSERT_NEAR(e.roll_rad, roll, 1e-12);
    ASSERT_NEAR(e.pitch_rad, pitch, 1e-12);
    ASSERT_NEAR(e.yaw_rad, yaw, 1e-12);
    ASSERT_NEAR(e.sin_roll, std::sin(roll), 1e-12);
    ASSERT_NEAR(e.cos_roll, std::cos(roll), 1e-12);
    ASSERT_NEAR(e.sin_pitch, std::sin(pitch), 1e-12);
    ASSERT_NEAR(e.cos_pitch, std::cos(pitch), 1e-12);
    ASSERT_NEAR(e.sin_yaw, std::sin(yaw), 1e-12);
    ASSERT_NEAR(e.cos_yaw, std::cos(yaw), 1e-12);
    // −q is the same rotation.
    ASSERT_NEAR(EulerFromQuaternion(-q).yaw_rad, yaw, 1e-12);
  }
}

// Euler-rate kinematics of docs/model.md §1.1 (body rates → Euler rates).
Eigen::Vector3d EulerRatesFromBodyRates(double roll, double pitch, const Eigen::Vector3d& w) {
  const double sf = std::sin(roll), cf = std::cos(roll), tt = std::tan(pitch), ct = std::cos(pitch);
  return {w.x() + sf * tt * w.y() + cf * tt * w.z(), cf * w.y() - sf * w.z(), (sf * w.y() + cf * w.z()) / ct};
}

TEST(Rotation, BodyRatesFromEulerRatesInvertsTheKinematics) {
  std::mt19937_64 rng(11);
  for (int n = 0; n < 1000; ++n) {
    const double roll = Uniform(rng, -M_PI, M_PI), pitch = Uniform(rng, -1.5, 1.5), yaw = Uniform(rng, -M_PI, M_PI);
    const Eigen::Vector3d w(Uniform(rng, -3, 3), Uniform(rng, -3, 3), Uniform(rng, -3, 3));
    const EulerAngles e = EulerFromQuaternion(QuaternionFromEuler(roll, pitch, yaw));
    const Eigen::Vector3d euler_rates = EulerRatesFromBodyRates(roll, pitch, w);
    // The forward map has 1/cos θ ≤ 14.1 terms: |Euler rates| up to ~130, so 1e-12 is ~50 ulps of them.
    ASSERT_LT((BodyRatesFromEulerRates(e, euler_rates) - w).lpNorm<Eigen::Infinity>(), 1e-12);
  }
}

// Independent of both formulas: the body rates are defined by Rᵀ Ṙ = [ω]×. Differentiate
// R(t) = Rz(ψ + ψ̇t)Ry(θ + θ̇t)Rx(φ + φ̇t) at t = 0 with a central difference (step δ = 1e-5: truncation
// ~δ²/6·|R'''| ≤ 1e-9 for rates ≤ 3 rad/s, round-off ~1e-16/δ = 1e-11), so 1e-8 is the bound.
TEST(Rotation, BodyRatesMatchTheDerivativeOfTheRotation) {
  std::mt19937_64 rng(13);
  for (int n = 0; n < 200; ++n) {
    const double roll = Uniform(rng, -M_PI, M_PI), pitch = Uniform(rng, -1.3, 1.3), yaw = Uniform(rng, -M_PI, M_PI);
    const Eigen::Vector3d d(Uniform(rng, -3, 3), Uniform(rng, -3, 3), Uniform(rng, -3, 3));  // φ̇, θ̇, ψ̇
    const auto R = [&](double t) { return Eigen::Matrix3d(Rz(yaw + d.z() * t) * Ry(pitch + d.y() * t) * Rx(roll + d.x() * t)); };
    const double delta = 1e-5;
    const Eigen::Matrix3d skew = R(0).transpose() * (R(delta) - R(-delta)) / (2 * delta);
    const Eigen::Vector3d w(skew(2, 1), skew(0, 2), skew(1, 0));
    const EulerAngles e = EulerFromQuaternion(QuaternionFromEuler(roll, pitch, yaw));
    ASSERT_LT((BodyRatesFromEulerRates(e, d) - w).lpNorm<Eigen::Infinity>(), 1e-8) << "n = " << n;
  }
}

TEST(Rotation, WrapAngleMapsIntoMinusPiPi) {
  EXPECT_EQ(WrapAngle(0.0), 0.0);
  EXPECT_EQ(WrapAngle(1.0), 1.0);
  EXPECT_EQ(WrapAngle(M_PI), M_PI);    // the interval is closed at +π ...
  EXPECT_EQ(WrapAngle(-M_PI), M_PI);   // ... and open at −π
  EXPECT_EQ(WrapAngle(3 * M_PI), M_PI);
  EXPECT_EQ(WrapAngle(-3 * M_PI), M_PI);
  EXPECT_NEAR(WrapAngle(2 * M_PI + 0.5), 0.5, 1e-15);
  EXPECT_NEAR(WrapAngle(-2 * M_PI - 0.5), -0.5, 1e-15);
  std::mt19937_64 rng(17);
  for (int n = 0; n < 10000; ++n) {
    const double a = Uniform(rng, -1000.0, 1000.0);
    const double w = WrapAngle(a);
    ASSERT_GT(w, -M_PI);
    ASSERT_LE(w, M_PI);
    // a − w is a whole number of turns (to the rounding of a ~1000 rad angle, ~1e-13).
    const double turns = (a - w) / (2 * M_PI);
    ASSERT_NEAR(turns, std::round(turns), 1e-12) << a;
  }
}

// docs/model.md §1.1: with ψ = 0, θ > 0 (nose down) tilts the thrust axis R e3 to +x and φ > 0 (left
// side up) tilts it to −y; ψ > 0 turns the nose from +x towards +y (counter-clockwise from above).
TEST(Rotation, SignFacts) {
  const Eigen::Vector3d e3(0, 0, 1), nose(1, 0, 0), left(0, 1, 0);
  const Eigen::Vector3d pitched = RotationFromQuaternion(QuaternionFromEuler(0.0, 0.3, 0.0)) * e3;
  EXPECT_GT(pitched.x(), 0.29);
  EXPECT_NEAR(pitched.y(), 0.0, 1e-15);
  EXPECT_LT((RotationFromQuaternion(QuaternionFromEuler(0.0, 0.3, 0.0)) * nose).z(), -0.29);  // nose down
  const Eigen::Matrix3d rolled = RotationFromQuaternion(QuaternionFromEuler(0.3, 0.0, 0.0));
  EXPECT_LT((rolled * e3).y(), -0.29);
  EXPECT_NEAR((rolled * e3).x(), 0.0, 1e-15);
  EXPECT_GT((rolled * left).z(), 0.29);  // left side up
  EXPECT_GT((RotationFromQuaternion(QuaternionFromEuler(0.0, 0.0, 0.3)) * nose).y(), 0.29);
}


// docs/controllers.md §2.4: the roll/pitch setpoints point the thrust axis R(φ_sp, θ_sp, ψ)·e3 along the wanted
// specific force u + g e3, at any yaw, and the thrust is m(g + u_z)/(cos φ cos θ) at the current
// attitude (altitude priority). Exact trigonometric inversions: agreement to round-off (1e-12).
TEST(ThrustAndTilt, SetpointsPointTheThrustAlongTheWantedForce) {
  const Airframe airframe = test::PaperAirframe();
  const double g = airframe.gravity_m_s2;
  std::mt19937_64 rng(19);
  for (int n = 0; n < 1000; ++n) {
    const double yaw = Uniform(rng, -M_PI, M_PI);
    const Eigen::Vector3d u(Uniform(rng, -4, 4), Uniform(rng, -4, 4), Uniform(rng, -3, 3));
    const double roll = Uniform(rng, -0.3, 0.3), pitch = Uniform(rng, -0.3, 0.3);
    const EulerAngles attitude = EulerFromQuaternion(QuaternionFromEuler(roll, pitch, yaw));
    const ThrustAndTilt out = ThrustAndTiltFromAcceleration(u, attitude, airframe, 1.5);
    const Eigen::Vector3d axis =
        RotationFromQuaternion(QuaternionFromEuler(out.roll_sp_rad, out.pitch_sp_rad, yaw)) * Eigen::Vector3d(0, 0, 1);
    const Eigen::Vector3d wanted = (u + Eigen::Vector3d(0, 0, g)).normalized();
    ASSERT_LT((axis - wanted).norm(), 1e-12) << "n = " << n;
    ASSERT_NEAR(out.thrust_N, airframe.mass_kg * (g + u.z()) / (std::cos(roll) * std::cos(pitch)), 1e-9);
  }
  // The tilt limit clamps each angle: u_x > 0 needs θ > 0, u_y < 0 needs φ > 0 (docs/model.md §1.1).
  const EulerAngles level = EulerFromQuaternion(Eigen::Vector4d(1, 0, 0, 0));
  const ThrustAndTilt steep = ThrustAndTiltFromAcceleration(Eigen::Vector3d(50, -50, 0), level, airframe, 0.3);
  EXPECT_EQ(steep.pitch_sp_rad, 0.3);
  EXPECT_EQ(steep.roll_sp_rad, 0.3);
}

// Corrected paper Eq. 20 (docs/controllers.md §2.6) against the rigid-body equation it inverts (§1.5):
// J ω̇ = τ − ω × (J ω) − ω × (J_r Ω_r e3). The torque returned for a wanted ω̇ must give back that ω̇,
// evaluated here with Eigen's cross product (independent of the component formulas).
TEST(TorqueFromAngularAcceleration, InvertsTheRigidBodyEquation) {
  const Airframe airframe = test::PaperAirframe();
  const Eigen::Vector3d& J = airframe.inertia_kg_m2;
  std::mt19937_64 rng(23);
  for (int n = 0; n < 1000; ++n) {
    const Eigen::Vector3d w(Uniform(rng, -5, 5), Uniform(rng, -5, 5), Uniform(rng, -5, 5));
    const Eigen::Vector3d wanted(Uniform(rng, -100, 100), Uniform(rng, -100, 100), Uniform(rng, -100, 100));
    const double net_rotor_speed = Uniform(rng, -400, 400);
    const Eigen::Vector3d tau = TorqueFromAngularAcceleration(wanted, w, net_rotor_speed, airframe);
    const Eigen::Vector3d h(0, 0, airframe.rotor_inertia_kg_m2 * net_rotor_speed);
    const Eigen::Vector3d achieved = (tau - w.cross(J.cwiseProduct(w)) - w.cross(h)).cwiseQuotient(J);
    // |τ| ~ 1 N·m: round-off ~1e-16 N·m divided by J ~ 0.01 gives ~1e-14 rad/s².
    ASSERT_LT((achieved - wanted).lpNorm<Eigen::Infinity>(), 1e-11) << "n = " << n;
  }
}

}  // namespace
}  // namespace quadtune
