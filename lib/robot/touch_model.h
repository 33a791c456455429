// The 3-DOF Touch: parameters (plant truth or a nominal variant), kinematics and Lagrangian dynamics.
//
// Joint angles q = (q1, q2, q3) in rad, OpenHaptics convention: q1 turret about the vertical z axis, q2 upper
// arm elevation above the horizontal, q3 the ABSOLUTE lower-arm angle from the downward vertical (not the
// elbow angle relative to the upper arm). Base frame: z up, x forward at q1 = 0.
//   r = l1 cos q2 + l2 sin q3,  x = r cos q1,  y = r sin q1,  z = l1 sin q2 - l2 cos q3.
// Dynamics: M(q) ddq + C(q, dq) dq + g(q) = tau  (friction and joint limits are separate, see friction.h).
// Bodies: turret (inertia about z), link 1 (mass, centre at com_fraction l1, principal inertias about its
// centre, axial along the link), link 2 (same, along the lower arm), reflected rotor inertias acting on the
// motor angles q1, q2, q3 (the Touch drives q3 through a cable from the base, so its rotor sees absolute q3).
#pragma once

#include <Eigen/Core>
#include <array>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace tempo {
class Fields;
}

namespace tempo::robot {

constexpr int kDof = 3;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct LinkParameters {
  double mass_kg = 0.0;
  double com_fraction = 0.5;        // centre of mass along the link, as a fraction of its length
  double inertia_perp_kgm2 = 0.0;   // about the centre, perpendicular to the link
  double inertia_axial_kgm2 = 0.0;  // about the link's own axis
};

struct FrictionParameters {
  Vec3 coulomb_Nm = Vec3::Zero();
  double static_over_coulomb = 1.4;  // breakaway torque = static_over_coulomb * Coulomb
  double stribeck_velocity_radps = 0.05;
  Vec3 viscous_Nms_per_rad = Vec3::Zero();
};

struct JointLimits {
  std::array<double, 2> q1_rad{-0.98, 0.98};
  std::array<double, 2> q2_rad{0.0, 1.75};
  std::array<double, 2> q3_minus_q2_rad{-0.81, 1.25};
  double stiffness_Nm_per_rad = 20.0;  // penalty end stops beyond the limits
  double damping_Nms_per_rad = 0.05;
};

struct RobotParameters {
  std::string name = "touch";
  std::string description;
  double l1_m = 0.134;
  double l2_m = 0.1325;
  JointLimits limits;
  double turret_inertia_kgm2 = 6e-4;
  LinkParameters link1;
  LinkParameters link2;
  Vec3 rotor_inertia_kgm2 = Vec3::Zero();
  double gravity_mps2 = 9.81;
  FrictionParameters friction;
  double torque_limit_Nm = 0.35;
  double encoder_resolution_rad = 4e-4;
};

// Loads a parameter file, applying `overrides` (a JSON merge patch, RFC 7386) before the strict read, so that
// a config can change single values. Throws ConfigError naming the file and JSON path.
RobotParameters LoadRobotParameters(const std::string& file, const nlohmann::json* overrides = nullptr);
// The robot file's keys described once (core/config_fields.h; every key required): the reader, the writer and
// the schema test use it. `description` (optional) is read and written beside it.
void DescribeRobotParameters(Fields& fields, RobotParameters& p);
// Strict read of the JSON object; `file` names the source in errors.
RobotParameters RobotParametersFromJson(const nlohmann::json& j, const std::string& file);
nlohmann::json RobotParametersToJson(const RobotParameters& p);

// sin and cos of the joint angles, computed once and shared by kinematics and dynamics.
struct ArmTrig {
  double s1, c1, s2, c2, s3, c3;
  double s32, c32;  // sin(q3 - q2), cos(q3 - q2)
  explicit ArmTrig(const Vec3& q);
  // The trig of q + delta from that of q by the angle-sum identities, with sin and cos of the small delta
  // by their Taylor series (exact to rounding for |delta| < 0.01 rad: the next term is below 1e-17).
  // Cheaper than six library calls in the plant's substeps; resynchronise with ArmTrig(q) every tick.
  void Advance(const Vec3& delta);
};

// Immutable model: parameters plus the constant coefficients of M(q) and g(q) derived from them.
class RobotModel {
 public:
  explicit RobotModel(const RobotParameters& p);
  const RobotParameters& params() const { return p_; }

  Vec3 TipPosition(const ArmTrig& t) const;
  Mat3 TipJacobian(const ArmTrig& t) const;  // d tip / d q
  Mat3 MassMatrix(const ArmTrig& t) const;
  // dM/dq_k for k = 0..2 (M depends on q2 and q3 only, so the first is zero).
  std::array<Mat3, 3> MassMatrixDerivatives(const ArmTrig& t) const;
  Vec3 Gravity(const ArmTrig& t) const;  // dV/dq
  // C(q, dq) dq in closed form (Christoffel symbols of M).
  Vec3 CoriolisCentrifugal(const ArmTrig& t, const Vec3& dq) const;
  // The matrix C(q, dq) with Christoffel symbols of the first kind, so that dM/dt - 2C is skew-symmetric.
  Mat3 CoriolisMatrix(const ArmTrig& t, const Vec3& dq) const;
  double KineticEnergy(const ArmTrig& t, const Vec3& dq) const;
  double PotentialEnergy(const ArmTrig& t) const;
  // Torque of the penalty end stops at (q, dq); zero inside the limits.
  Vec3 JointLimitTorque(const Vec3& q, const Vec3& dq) const;
  bool WithinLimits(const Vec3& q) const;
  // The joint angles that put the tip at `tip` with the elbow bent the Touch's way (q3 - q2 within its
  // limits); false when the point is out of reach.
  bool InverseKinematics(const Vec3& tip, Vec3& q) const;

  // Convenience overloads taking q.
  Vec3 TipPosition(const Vec3& q) const { return TipPosition(ArmTrig(q)); }
  Mat3 TipJacobian(const Vec3& q) const { return TipJacobian(ArmTrig(q)); }
  Mat3 MassMatrix(const Vec3& q) const { return MassMatrix(ArmTrig(q)); }
  Vec3 Gravity(const Vec3& q) const { return Gravity(ArmTrig(q)); }

 private:
  RobotParameters p_;
  // M11 = a0 + a_c2 cos^2 q2 + a_s2 sin^2 q2 + m2 (l1 cos q2 + c2 sin q3)^2 + a_s3 sin^2 q3 + a_c3 cos^2 q3
  double a0_, a_c2_, a_s2_, a_s3_, a_c3_;
  double m2_, l1_, c2_;     // link-2 mass, l1, link-2 centre distance
  double m22_, m33_, e23_;  // M22, M33 constants; M23 = e23 sin(q3 - q2)
  double g2_, g3_;          // g = (0, g2 cos q2, g3 sin q3)
};

}  // namespace tempo::robot
