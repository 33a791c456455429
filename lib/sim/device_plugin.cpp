// The simulated Touch as a device library (control/tempo_device.h): the same SimulatedDevice as in
// process, opened from the trial tempo passes (the plant's parameters, the sim config, the noise seed, the
// start pose), so that a rollout through it is the in-process rollout bit for bit. What the tests load;
// a lab's adapter for its SDK has the same shape.
#include <array>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "control/tempo_device.h"
#include "core/error.h"
#include "core/json_reader.h"
#include "robot/touch_model.h"
#include "sim/arm.h"
#include "sim/sim_config.h"

struct tempo_device {
  tempo::robot::RobotModel truth;
  std::unique_ptr<tempo::sim::SimulatedDevice> device;
  std::string error;
};

namespace {

tempo_device* Open(const char* config_json, char* err, size_t err_size) {
  try {
    const nlohmann::json j = tempo::JsonReader::Parse(config_json, "device config");
    tempo::JsonReader r(j, "device config");
    tempo::JsonReader own = r.Object("config", tempo::Need::kOptional);
    own.Finish();  // the simulated device takes no settings of its own
    const nlohmann::json* trial = r.Raw("trial", tempo::Need::kRequired);
    r.Finish();
    tempo::JsonReader t(*trial, "device config", "/trial");
    const nlohmann::json* robot = t.Raw("robot", tempo::Need::kRequired);
    const nlohmann::json* sim_json = t.Raw("sim", tempo::Need::kRequired);
    std::array<double, 3> q0{};
    t.Read("q0_rad", q0, tempo::Need::kRequired);
    const nlohmann::json* seed = t.Raw("seed", tempo::Need::kRequired);
    t.Finish();
    if (!seed->is_number_unsigned())
      t.Fail("seed", "expected an unsigned integer, got " + tempo::Excerpt(*seed));
    const tempo::sim::SimConfig sim =
        tempo::sim::ReadSimConfig(tempo::JsonReader(*sim_json, "device config", "/trial/sim"));
    auto d = new tempo_device{
        tempo::robot::RobotModel(tempo::robot::RobotParametersFromJson(*robot, "device config")), nullptr,
        ""};
    d->device = std::make_unique<tempo::sim::SimulatedDevice>(d->truth, sim.arm, sim.rates, sim.paper,
                                                              seed->get<uint64_t>());
    d->device->Reset(Eigen::Vector3d(q0[0], q0[1], q0[2]));
    return d;
  } catch (const std::exception& e) {
    std::snprintf(err, err_size, "%s", e.what());
    return nullptr;
  }
}

int ReadAngles(tempo_device* d, double q[3]) {
  const Eigen::Vector3d a = d->device->ReadAngles();
  for (int i = 0; i < 3; ++i) q[i] = a[i];
  return 0;
}

int WriteTorques(tempo_device* d, const double tau[3]) {
  d->device->WriteTorques(Eigen::Vector3d(tau[0], tau[1], tau[2]));
  return 0;
}

int Advance(tempo_device* d, double t_s) {
  d->device->Advance(t_s, nullptr);
  return 0;
}

int ReadPen(tempo_device* d, double tip[3], double force[3]) {
  const Eigen::Vector3d p = d->device->tip_m();
  const Eigen::Vector3d& f = d->device->contact_force_N();
  for (int i = 0; i < 3; ++i) {
    tip[i] = p[i];
    force[i] = f[i];
  }
  return 0;
}

const char* Error(tempo_device* d) { return d->error.c_str(); }
void Close(tempo_device* d) { delete d; }

const tempo_device_api kApi{TEMPO_DEVICE_ABI,
                            "tempo simulated Touch",
                            Open,
                            ReadAngles,
                            WriteTorques,
                            Advance,
                            ReadPen,
                            Error,
                            Close};

}  // namespace

extern "C" const tempo_device_api* tempo_device_entry(void) { return &kApi; }
