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

SimConfig ReadSimConfig(JsonReader r) {
  SimConfig c;
  r.Read("robot", c.robot_file, Need::kOptional);
  if (const nlohmann::json* o = r.Raw("robot_overrides", Need::kOptional)) {
    if (!o->is_object())
      r.Fail("robot_overrides", "expected an object (a JSON merge patch), got " + Excerpt(*o));
    c.robot_overrides = *o;
  }
  c.robot = ReadRobot(r, c);
  r.Read("control_rate_hz", c.rates.control_hz, Need::kOptional, Range::Closed(100, 10000));
  r.Read("plant_substeps", c.rates.plant_substeps, Need::kOptional, Range::Closed(1, 100));
  {
    JsonReader g = r.Object("bilateral", Need::kOptional);
    g.Read("kp", c.gains.kp, Need::kOptional, Range::NonNegative());
    g.Read("kd", c.gains.kd, Need::kOptional, Range::NonNegative());
    g.Read("kf", c.gains.kf, Need::kOptional, Range::NonNegative());
    g.Finish();
  }
  {
    JsonReader o = r.Object("observers", Need::kOptional);
    o.Read("velocity_cutoff_radps", c.arm.cutoffs.velocity_radps, Need::kOptional,
           Range::Closed(1.0, 5000.0));
    o.Read("dob_cutoff_radps", c.arm.cutoffs.dob_radps, Need::kOptional, Range::Closed(1.0, 5000.0));
    o.Read("rfob_cutoff_radps", c.arm.cutoffs.rfob_radps, Need::kOptional, Range::Closed(1.0, 5000.0));
    o.Finish();
  }
  {
    JsonReader m = r.Object("nominal_mismatch", Need::kOptional);
    m.Read("inertia", c.arm.mismatch.inertia, Need::kOptional, Range::Closed(-0.5, 0.5));
    m.Read("gravity", c.arm.mismatch.gravity, Need::kOptional, Range::Closed(-0.5, 0.5));
    m.Read("friction", c.arm.mismatch.friction, Need::kOptional, Range::Closed(-1.0, 1.0));
    m.Finish();
  }
  std::array<double, 3> pose = ToArray(c.arm.nominal_pose_rad);
  r.Read("nominal_pose_rad", pose, Need::kOptional, Range::Closed(-3.2, 3.2));
  c.arm.nominal_pose_rad = Vec3(pose[0], pose[1], pose[2]);
  r.Read("encoder_noise_rad", c.arm.encoder_noise_rad, Need::kOptional, Range::Closed(0.0, 0.01));
  {
    JsonReader p = r.Object("paper", Need::kOptional);
    p.Read("height_m", c.paper.height_m, Need::kOptional, Range::Closed(-0.3, 0.3));
    p.Read("normal_stiffness_Npm", c.paper.normal_stiffness_Npm, Need::kOptional, Range::Positive());
    p.Read("normal_damping_Nspm", c.paper.normal_damping_Nspm, Need::kOptional, Range::NonNegative());
    p.Read("friction_static", c.paper.friction_static, Need::kOptional, Range::Closed(0.0, 2.0));
    p.Read("friction_kinetic", c.paper.friction_kinetic, Need::kOptional, Range::Closed(0.0, 2.0));
    p.Read("tangential_stiffness_Npm", c.paper.tangential_stiffness_Npm, Need::kOptional, Range::Positive());
    p.Read("tangential_damping_Nspm", c.paper.tangential_damping_Nspm, Need::kOptional, Range::NonNegative());
    if (c.paper.friction_kinetic > c.paper.friction_static)
      p.Fail("friction_kinetic", "expected at most friction_static (" +
                                     std::to_string(c.paper.friction_static) + "), got " +
                                     std::to_string(c.paper.friction_kinetic));
    p.Finish();
  }
  r.Finish();
  return c;
}

SimConfig LoadSimConfig(const std::string& file) {
  const nlohmann::json j = JsonReader::ParseFile(file);
  return ReadSimConfig(JsonReader(j, file));
}

nlohmann::json SimConfigToJson(const SimConfig& c) {
  return {{"robot", c.robot_file},
          {"robot_overrides", c.robot_overrides},
          {"control_rate_hz", c.rates.control_hz},
          {"plant_substeps", c.rates.plant_substeps},
          {"bilateral", {{"kp", c.gains.kp}, {"kd", c.gains.kd}, {"kf", c.gains.kf}}},
          {"observers",
           {{"velocity_cutoff_radps", c.arm.cutoffs.velocity_radps},
            {"dob_cutoff_radps", c.arm.cutoffs.dob_radps},
            {"rfob_cutoff_radps", c.arm.cutoffs.rfob_radps}}},
          {"nominal_mismatch",
           {{"inertia", c.arm.mismatch.inertia},
            {"gravity", c.arm.mismatch.gravity},
            {"friction", c.arm.mismatch.friction}}},
          {"nominal_pose_rad", ToArray(c.arm.nominal_pose_rad)},
          {"encoder_noise_rad", c.arm.encoder_noise_rad},
          {"paper",
           {{"height_m", c.paper.height_m},
            {"normal_stiffness_Npm", c.paper.normal_stiffness_Npm},
            {"normal_damping_Nspm", c.paper.normal_damping_Nspm},
            {"friction_static", c.paper.friction_static},
            {"friction_kinetic", c.paper.friction_kinetic},
            {"tangential_stiffness_Npm", c.paper.tangential_stiffness_Npm},
            {"tangential_damping_Nspm", c.paper.tangential_damping_Nspm}}}};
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
