// The simulated Touch as a device library (control/tempo_device.h): the same SimulatedDevice as in
// process, opened from the trial tempo passes (the plant's parameters, the sim config, the noise seed, the
// start pose), so that a rollout through it is the in-process rollout bit for bit. What the tests load;
// a lab's adapter for its SDK has the same shape.
#include <cstdio>
#include <memory>
#include <string>

#include "control/tempo_device.h"
#include "device/simulated.h"

struct tempo_device {
  tempo::device::OpenedDevice opened;
  std::string error;
};

namespace {

tempo_device* Open(const char* config_json, char* err, size_t err_size) {
  try {
    return new tempo_device{tempo::device::OpenedDevice(config_json, "device config"), ""};
  } catch (const std::exception& e) {
    std::snprintf(err, err_size, "%s", e.what());
    return nullptr;
  }
}

int ReadAngles(tempo_device* d, double q[3]) {
  const Eigen::Vector3d a = d->opened.device().ReadAngles();
  for (int i = 0; i < 3; ++i) q[i] = a[i];
  return 0;
}

int WriteTorques(tempo_device* d, const double tau[3]) {
  d->opened.device().WriteTorques(Eigen::Vector3d(tau[0], tau[1], tau[2]));
  return 0;
}

int Advance(tempo_device* d, double t_s) {
  d->opened.Advance(t_s);
  return 0;
}

int ReadPen(tempo_device* d, double tip[3], double force[3]) {
  const Eigen::Vector3d p = d->opened.device().tip_m();
  const Eigen::Vector3d& f = d->opened.device().contact_force_N();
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
