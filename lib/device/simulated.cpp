#include "device/simulated.h"

#include <array>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/json_reader.h"
#include "sim/sim_config.h"

namespace tempo::device {

SimulatedArmDevice::SimulatedArmDevice(const Trial& t)
    : device_(*t.truth, t.sim->arm, t.sim->rates,
              t.arm == Arm::kReplica ? std::optional(t.sim->paper) : std::nullopt, t.seed),
      external_(!t.forces                ? nullptr
                : t.arm == Arm::kPrimary ? writing::Hand(*t.forces)
                                         : writing::Pushes(*t.forces)) {
  device_.Reset(t.q0);
}

OpenedDevice::OpenedDevice(const std::string& config_json, const std::string& where) {
  const nlohmann::json j = JsonReader::Parse(config_json, where);
  JsonReader r(j, where);
  JsonReader own = r.Object("config", Need::kOptional);
  own.Finish();  // the simulated device takes no settings of its own
  const nlohmann::json* trial = r.Raw("trial", Need::kRequired);
  r.Finish();
  JsonReader t(*trial, where, "/trial");
  const nlohmann::json* robot = t.Raw("robot", Need::kRequired);
  const nlohmann::json* sim_json = t.Raw("sim", Need::kRequired);
  std::array<double, 3> q0{};
  t.Read("q0_rad", q0, Need::kRequired);
  const nlohmann::json* seed = t.Raw("seed", Need::kRequired);
  std::string arm = "replica";
  t.ReadChoice("arm", arm, Need::kOptional, {"primary", "replica"});
  if (t.Has("operator"))
    forces_ = std::make_unique<writing::OperatorForces>(
        writing::OperatorForcesFromJson(t.Object("operator", Need::kRequired)));
  t.Finish();
  if (!seed->is_number_unsigned()) t.Fail("seed", "expected an unsigned integer, got " + Excerpt(*seed));
  sim_ = std::make_unique<sim::SimConfig>(sim::ReadSimConfig(JsonReader(*sim_json, where, "/trial/sim")));
  truth_ = std::make_unique<robot::RobotModel>(robot::RobotParametersFromJson(*robot, where));
  arm_ = std::make_unique<SimulatedArmDevice>(
      Trial{truth_.get(), sim_.get(), seed->get<uint64_t>(), Eigen::Vector3d(q0[0], q0[1], q0[2]),
            arm == "primary" ? Arm::kPrimary : Arm::kReplica, forces_.get()});
}

}  // namespace tempo::device
