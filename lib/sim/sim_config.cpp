#include "sim/sim_config.h"

#include "core/version.h"

namespace tempo::sim {

namespace {
std::array<double, 3> ToArray(const Vec3& v) { return {v[0], v[1], v[2]}; }

// The robot file as the overrides patch it, read once. A bad value that the overrides set is this config's
// mistake: named here, at its JSON path under robot_overrides, with the robot file it patches as context. A
// bad robot file itself is left to LoadRobotOf, which names it (null here).
std::shared_ptr<const robot::RobotParameters> ReadRobot(const JsonReader& r, const SimConfig& c) {
  const std::string robot_path = ResolveDataPath(c.robot_file);
  try {
    return std::make_shared<const robot::RobotParameters>(
        robot::LoadRobotParameters(robot_path, &c.robot_overrides));
  } catch (const InputError& e) {
    const std::string& field = e.field();
    if (c.robot_overrides.empty() || field.empty() || field.front() != '/') return nullptr;
    bool overridden = false;
    try {
      overridden = c.robot_overrides.contains(nlohmann::json::json_pointer(field));
    } catch (const nlohmann::json::exception&) {
    }
    if (!overridden) return nullptr;
    r.Fail("robot_overrides" + field, e.reason() + " (overriding " + robot_path + ")");
  }
}

}  // namespace

void DescribeSimConfig(Fields& f, SimConfig& c) {
  f.Integer("control_rate_hz", c.rates.control_hz, Range::Closed(100, 10000));
  f.Integer("plant_substeps", c.rates.plant_substeps, Range::Closed(1, 100));
  f.Object("bilateral", [&](Fields& g) {
    g.Number("kp", c.gains.kp, Range::NonNegative());
    g.Number("kd", c.gains.kd, Range::NonNegative());
    g.Number("kf", c.gains.kf, Range::NonNegative());
  });
  f.Object("observers", [&](Fields& o) {
    o.Number("velocity_cutoff_radps", c.arm.cutoffs.velocity_radps, Range::Closed(1.0, 5000.0));
    o.Number("dob_cutoff_radps", c.arm.cutoffs.dob_radps, Range::Closed(1.0, 5000.0));
    o.Number("rfob_cutoff_radps", c.arm.cutoffs.rfob_radps, Range::Closed(1.0, 5000.0));
  });
  f.Object("nominal_mismatch", [&](Fields& m) {
    m.Number("inertia", c.arm.mismatch.inertia, Range::Closed(-0.5, 0.5));
    m.Number("gravity", c.arm.mismatch.gravity, Range::Closed(-0.5, 0.5));
    m.Number("friction", c.arm.mismatch.friction, Range::Closed(-1.0, 1.0));
  });
  std::array<double, 3> pose = ToArray(c.arm.nominal_pose_rad);
  f.Triple("nominal_pose_rad", pose, Range::Closed(-3.2, 3.2));
  c.arm.nominal_pose_rad = Vec3(pose[0], pose[1], pose[2]);
  f.Number("encoder_noise_rad", c.arm.encoder_noise_rad, Range::Closed(0.0, 0.01));
  f.Object("paper", [&](Fields& p) {
    p.Number("height_m", c.paper.height_m, Range::Closed(-0.3, 0.3));
    p.Number("normal_stiffness_Npm", c.paper.normal_stiffness_Npm, Range::Positive());
    p.Number("normal_damping_Nspm", c.paper.normal_damping_Nspm, Range::NonNegative());
    p.Number("friction_static", c.paper.friction_static, Range::Closed(0.0, 2.0));
    p.Number("friction_kinetic", c.paper.friction_kinetic, Range::Closed(0.0, 2.0));
    p.Number("tangential_stiffness_Npm", c.paper.tangential_stiffness_Npm, Range::Positive());
    p.Number("tangential_damping_Nspm", c.paper.tangential_damping_Nspm, Range::NonNegative());
    p.Require(c.paper.friction_kinetic <= c.paper.friction_static, "friction_kinetic",
              "expected at most friction_static (" + std::to_string(c.paper.friction_static) + "), got " +
                  std::to_string(c.paper.friction_kinetic));
  });
}

SimConfig ReadSimConfig(JsonReader r) {
  SimConfig c;
  r.Read("robot", c.robot_file, Need::kOptional);
  if (const nlohmann::json* o = r.Raw("robot_overrides", Need::kOptional)) {
    if (!o->is_object())
      r.Fail("robot_overrides", "expected an object (a JSON merge patch), got " + Excerpt(*o));
    c.robot_overrides = *o;
  }
  c.robot = ReadRobot(r, c);
  FieldReader fields(r);
  DescribeSimConfig(fields, c);
  r.Finish();
  return c;
}

SimConfig LoadSimConfig(const std::string& file) {
  const nlohmann::json j = JsonReader::ParseFile(file);
  return ReadSimConfig(JsonReader(j, file));
}

nlohmann::json SimConfigToJson(const SimConfig& c) {
  nlohmann::json j{{"robot", c.robot_file}, {"robot_overrides", c.robot_overrides}};
  FieldWriter fields(j);
  SimConfig copy = c;
  DescribeSimConfig(fields, copy);
  return j;
}

robot::RobotParameters LoadRobotOf(const SimConfig& c) {
  if (c.robot) return *c.robot;
  try {
    return robot::LoadRobotParameters(ResolveDataPath(c.robot_file), &c.robot_overrides);
  } catch (const InputError& e) {
    // The robot file's fields as the sim config's robot_overrides patched them: the value may be either's.
    if (c.robot_overrides.is_null() || c.robot_overrides.empty()) throw;
    throw InputError(e, " (the robot file as patched by the sim config's /robot_overrides " +
                            Excerpt(c.robot_overrides) + ")");
  }
}

}  // namespace tempo::sim
