#include "robot/touch_model.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/config_fields.h"
#include "core/json_reader.h"

namespace tempo::robot {

namespace {

Vec3 ToVec3(const std::array<double, 3>& a) { return Vec3(a[0], a[1], a[2]); }
std::array<double, 3> ToArray(const Vec3& v) { return {v[0], v[1], v[2]}; }

void DescribeLink(Fields& f, LinkParameters& l) {
  f.Number("mass_kg", l.mass_kg, Range::NonNegative());
  f.Number("com_fraction", l.com_fraction, Range::Closed(0.0, 1.0));
  f.Number("inertia_perp_kgm2", l.inertia_perp_kgm2, Range::NonNegative());
  f.Number("inertia_axial_kgm2", l.inertia_axial_kgm2, Range::NonNegative());
}

void Interval(Fields& f, const char* key, std::array<double, 2>& interval) {
  f.Pair(key, interval, Range::Closed(-3.2, 3.2));
  f.Require(interval[0] < interval[1], key,
            "expected [low, high] with low < high, got [" + std::to_string(interval[0]) + ", " +
                std::to_string(interval[1]) + "]");
}

// A joint-space vector as the file's array of three.
void Vector(Fields& f, const char* key, Vec3& v, Range range) {
  std::array<double, 3> a = ToArray(v);
  f.Triple(key, a, range);
  v = ToVec3(a);
}

// One-sided penalty: pushes back only while the coordinate is beyond the bound and not already leaving.
double EndStop(double x, double dx, double lo, double hi, double k, double d) {
  if (x < lo) return std::max(0.0, k * (lo - x) - d * dx);
  if (x > hi) return std::min(0.0, k * (hi - x) - d * dx);
  return 0.0;
}

}  // namespace

void DescribeRobotParameters(Fields& f, RobotParameters& p) {
  f.Text("name", p.name);
  f.Object("kinematics", [&](Fields& k) {
    k.Number("l1_m", p.l1_m, Range::Closed(0.01, 1.0));
    k.Number("l2_m", p.l2_m, Range::Closed(0.01, 1.0));
  });
  f.Object("joint_limits", [&](Fields& l) {
    Interval(l, "q1_rad", p.limits.q1_rad);
    Interval(l, "q2_rad", p.limits.q2_rad);
    Interval(l, "q3_minus_q2_rad", p.limits.q3_minus_q2_rad);
    l.Number("stiffness_Nm_per_rad", p.limits.stiffness_Nm_per_rad, Range::NonNegative());
    l.Number("damping_Nms_per_rad", p.limits.damping_Nms_per_rad, Range::NonNegative());
  });
  f.Object("inertia", [&](Fields& in) {
    in.Number("turret_kgm2", p.turret_inertia_kgm2, Range::NonNegative());
    in.Object("link1", [&](Fields& l) { DescribeLink(l, p.link1); });
    in.Object("link2", [&](Fields& l) { DescribeLink(l, p.link2); });
    Vector(in, "rotor_kgm2", p.rotor_inertia_kgm2, Range::NonNegative());
    // The inertia must stay positive definite for every pose: the rotor and link terms guarantee it only if
    // the diagonal constants are positive.
    in.Require(p.turret_inertia_kgm2 + p.rotor_inertia_kgm2[0] > 0.0, "turret_kgm2",
               "turret plus rotor inertia must be positive");
  });
  f.Number("gravity_mps2", p.gravity_mps2, Range::Closed(0.0, 100.0));
  f.Object("friction", [&](Fields& fr) {
    Vector(fr, "coulomb_Nm", p.friction.coulomb_Nm, Range::NonNegative());
    fr.Number("static_over_coulomb", p.friction.static_over_coulomb, Range::Closed(1.0, 10.0));
    fr.Number("stribeck_velocity_radps", p.friction.stribeck_velocity_radps, Range::Positive());
    Vector(fr, "viscous_Nms_per_rad", p.friction.viscous_Nms_per_rad, Range::NonNegative());
  });
  f.Object("actuator", [&](Fields& a) { a.Number("torque_limit_Nm", p.torque_limit_Nm, Range::Positive()); });
  f.Object("encoder",
           [&](Fields& e) { e.Number("resolution_rad", p.encoder_resolution_rad, Range::NonNegative()); });
}

RobotParameters RobotParametersFromJson(const nlohmann::json& j, const std::string& file) {
  RobotParameters p;
  JsonReader r(j, file);
  FieldReader fields(r, Need::kRequired);
  DescribeRobotParameters(fields, p);
  r.Read("description", p.description, Need::kOptional);
  r.Finish();
  return p;
}

RobotParameters LoadRobotParameters(const std::string& file, const nlohmann::json* overrides) {
  nlohmann::json j = JsonReader::ParseFile(file);
  if (overrides && !overrides->is_null()) j.merge_patch(*overrides);
  return RobotParametersFromJson(j, file);
}

nlohmann::json RobotParametersToJson(const RobotParameters& p) {
  nlohmann::json j{{"description", p.description}};
  FieldWriter fields(j);
  RobotParameters copy = p;
  DescribeRobotParameters(fields, copy);
  return j;
}

ArmTrig::ArmTrig(const Vec3& q)
    : s1(std::sin(q[0])),
      c1(std::cos(q[0])),
      s2(std::sin(q[1])),
      c2(std::cos(q[1])),
      s3(std::sin(q[2])),
      c3(std::cos(q[2])) {
  s32 = s3 * c2 - c3 * s2;
  c32 = c3 * c2 + s3 * s2;
}

void ArmTrig::Advance(const Vec3& d) {
  const auto rotate = [](double& s, double& c, double x) {
    const double x2 = x * x;
    const double sx = x * (1.0 - x2 * (1.0 / 6.0) * (1.0 - x2 * (1.0 / 20.0)));
    const double cx = 1.0 - x2 * 0.5 * (1.0 - x2 * (1.0 / 12.0) * (1.0 - x2 * (1.0 / 30.0)));
    const double s_new = s * cx + c * sx;
    c = c * cx - s * sx;
    s = s_new;
  };
  rotate(s1, c1, d[0]);
  rotate(s2, c2, d[1]);
  rotate(s3, c3, d[2]);
  s32 = s3 * c2 - c3 * s2;
  c32 = c3 * c2 + s3 * s2;
}

RobotModel::RobotModel(const RobotParameters& p) : p_(p) {
  const double m1 = p.link1.mass_kg, c1 = p.link1.com_fraction * p.l1_m;
  m2_ = p.link2.mass_kg;
  l1_ = p.l1_m;
  c2_ = p.link2.com_fraction * p.l2_m;
  a0_ = p.turret_inertia_kgm2 + p.rotor_inertia_kgm2[0];
  a_c2_ = m1 * c1 * c1 + p.link1.inertia_perp_kgm2;
  a_s2_ = p.link1.inertia_axial_kgm2;
  a_s3_ = p.link2.inertia_perp_kgm2;
  a_c3_ = p.link2.inertia_axial_kgm2;
  m22_ = p.rotor_inertia_kgm2[1] + m1 * c1 * c1 + p.link1.inertia_perp_kgm2 + m2_ * l1_ * l1_;
  m33_ = p.rotor_inertia_kgm2[2] + m2_ * c2_ * c2_ + p.link2.inertia_perp_kgm2;
  e23_ = m2_ * l1_ * c2_;
  g2_ = p.gravity_mps2 * (m1 * c1 + m2_ * l1_);
  g3_ = p.gravity_mps2 * m2_ * c2_;
}

Vec3 RobotModel::TipPosition(const ArmTrig& t) const {
  const double r = p_.l1_m * t.c2 + p_.l2_m * t.s3;
  return Vec3(r * t.c1, r * t.s1, p_.l1_m * t.s2 - p_.l2_m * t.c3);
}

Mat3 RobotModel::TipJacobian(const ArmTrig& t) const {
  const double r = p_.l1_m * t.c2 + p_.l2_m * t.s3;
  const double l1 = p_.l1_m, l2 = p_.l2_m;
  Mat3 J;
  J << -r * t.s1, -l1 * t.s2 * t.c1, l2 * t.c3 * t.c1,  //
      r * t.c1, -l1 * t.s2 * t.s1, l2 * t.c3 * t.s1,    //
      0.0, l1 * t.c2, l2 * t.s3;
  return J;
}

Mat3 RobotModel::MassMatrix(const ArmTrig& t) const {
  const double rho = l1_ * t.c2 + c2_ * t.s3;  // horizontal distance of link 2's centre from the z axis
  const double m11 = a0_ + a_c2_ * t.c2 * t.c2 + a_s2_ * t.s2 * t.s2 + m2_ * rho * rho + a_s3_ * t.s3 * t.s3 +
                     a_c3_ * t.c3 * t.c3;
  const double m23 = e23_ * t.s32;
  Mat3 M;
  M << m11, 0.0, 0.0,  //
      0.0, m22_, m23,  //
      0.0, m23, m33_;
  return M;
}

std::array<Mat3, 3> RobotModel::MassMatrixDerivatives(const ArmTrig& t) const {
  const double rho = l1_ * t.c2 + c2_ * t.s3;
  std::array<Mat3, 3> d{Mat3::Zero(), Mat3::Zero(), Mat3::Zero()};
  d[1](0, 0) = 2.0 * (a_s2_ - a_c2_) * t.s2 * t.c2 - 2.0 * m2_ * rho * l1_ * t.s2;
  d[2](0, 0) = 2.0 * (a_s3_ - a_c3_) * t.s3 * t.c3 + 2.0 * m2_ * rho * c2_ * t.c3;
  d[1](1, 2) = d[1](2, 1) = -e23_ * t.c32;
  d[2](1, 2) = d[2](2, 1) = e23_ * t.c32;
  return d;
}

Vec3 RobotModel::Gravity(const ArmTrig& t) const { return Vec3(0.0, g2_ * t.c2, g3_ * t.s3); }

Vec3 RobotModel::CoriolisCentrifugal(const ArmTrig& t, const Vec3& dq) const {
  // h_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) dq_j dq_k, written out for this M (nothing depends on q1).
  const double rho = l1_ * t.c2 + c2_ * t.s3;
  const double d2m11 = 2.0 * (a_s2_ - a_c2_) * t.s2 * t.c2 - 2.0 * m2_ * rho * l1_ * t.s2;
  const double d3m11 = 2.0 * (a_s3_ - a_c3_) * t.s3 * t.c3 + 2.0 * m2_ * rho * c2_ * t.c3;
  const double e = e23_ * t.c32;
  return Vec3((d2m11 * dq[1] + d3m11 * dq[2]) * dq[0],  //
              e * dq[2] * dq[2] - 0.5 * d2m11 * dq[0] * dq[0],
              -e * dq[1] * dq[1] - 0.5 * d3m11 * dq[0] * dq[0]);
}

Mat3 RobotModel::CoriolisMatrix(const ArmTrig& t, const Vec3& dq) const {
  const auto d = MassMatrixDerivatives(t);
  Mat3 C = Mat3::Zero();
  for (int i = 0; i < kDof; ++i)
    for (int j = 0; j < kDof; ++j)
      for (int k = 0; k < kDof; ++k) C(i, j) += 0.5 * (d[k](i, j) + d[j](i, k) - d[i](j, k)) * dq[k];
  return C;
}

double RobotModel::KineticEnergy(const ArmTrig& t, const Vec3& dq) const {
  return 0.5 * dq.dot(MassMatrix(t) * dq);
}

double RobotModel::PotentialEnergy(const ArmTrig& t) const { return g2_ * t.s2 - g3_ * t.c3; }

Vec3 RobotModel::JointLimitTorque(const Vec3& q, const Vec3& dq) const {
  const auto& L = p_.limits;
  const double k = L.stiffness_Nm_per_rad, d = L.damping_Nms_per_rad;
  const double t1 = EndStop(q[0], dq[0], L.q1_rad[0], L.q1_rad[1], k, d);
  const double t2 = EndStop(q[1], dq[1], L.q2_rad[0], L.q2_rad[1], k, d);
  // The elbow stop acts on e = q3 - q2; its generalised force on (q2, q3) is (-1, 1) times its torque.
  const double te = EndStop(q[2] - q[1], dq[2] - dq[1], L.q3_minus_q2_rad[0], L.q3_minus_q2_rad[1], k, d);
  return Vec3(t1, t2 - te, te);
}

bool RobotModel::WithinLimits(const Vec3& q) const {
  const auto& L = p_.limits;
  const double e = q[2] - q[1];
  return q[0] >= L.q1_rad[0] && q[0] <= L.q1_rad[1] && q[1] >= L.q2_rad[0] && q[1] <= L.q2_rad[1] &&
         e >= L.q3_minus_q2_rad[0] && e <= L.q3_minus_q2_rad[1];
}

bool RobotModel::InverseKinematics(const Vec3& tip, Vec3& q) const {
  // In the arm's vertical plane (r, z) = l1 (cos a, sin a) + l2 (cos b, sin b) with a = q2, b = q3 - pi/2:
  // a planar two-link chain in absolute angles; the Touch's elbow has b - a < 0.
  const double l1 = p_.l1_m, l2 = p_.l2_m;
  const double r = std::hypot(tip.x(), tip.y()), z = tip.z();
  const double c = (r * r + z * z - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  if (c < -1.0 || c > 1.0) return false;
  const double bend = -std::acos(c);  // b - a
  const double a = std::atan2(z, r) - std::atan2(l2 * std::sin(bend), l1 + l2 * std::cos(bend));
  q = Vec3(std::atan2(tip.y(), tip.x()), a, a + bend + M_PI / 2);
  return true;
}

}  // namespace tempo::robot
