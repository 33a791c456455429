/* tempo's device ABI, version 1 (C): a robot behind a shared library that tempo loads with dlopen.
 *
 * A device is what a robot gives a program through its SDK each control period: its encoder's angles to
 * read, its motors' torques to write (control/device.h; OpenHaptics' hdGetDoublev(HD_CURRENT_JOINT_ANGLES)
 * and hdSetDoublev(HD_CURRENT_JOINT_TORQUE) fit it). tempo's control stack, the model, safety and the logs
 * stay in tempo. The library exports one function, tempo_device_entry, returning a table of these calls;
 * tempo refuses a library without it or of another `abi`. Every call but close returns 0 on success, and on
 * failure nonzero with the reason in `error`. docs/design.md, "Control", and docs/devices.md.
 */
#ifndef TEMPO_DEVICE_H
#define TEMPO_DEVICE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define TEMPO_DEVICE_ABI 1

typedef struct tempo_device tempo_device; /* the library's own state */

typedef struct tempo_device_api {
  int abi;          /* TEMPO_DEVICE_ABI */
  const char* name; /* what the device is, for logs: "tempo simulated Touch" */
  /* Opens the device at rest. `config_json`: {"config": <the run config's device.config>, "trial": <what
   * tempo knows of the trial: the simulator's plant, paper, seed and start pose (a simulated device uses
   * them; a real one may ignore them)>}. NULL on failure, the reason written to err (err_size bytes). */
  tempo_device* (*open)(const char* config_json, char* err, size_t err_size);
  int (*read_angles)(tempo_device* d, double q_rad[3]);
  int (*write_torques)(tempo_device* d, const double tau_Nm[3]);
  /* One control period passes: a simulated device integrates it; a real one returns at its next tick. */
  int (*advance)(tempo_device* d, double t_s);
  /* The pen's tip (m, base frame) and the paper's force on it (N); NULL where the device has no such
   * sensor (tempo then logs the tip of the measured angles and no force). */
  int (*read_pen)(tempo_device* d, double tip_m[3], double force_N[3]);
  const char* (*error)(tempo_device* d); /* the last failure in words */
  void (*close)(tempo_device* d);
} tempo_device_api;

/* The one symbol a device library exports. */
const tempo_device_api* tempo_device_entry(void);
typedef const tempo_device_api* (*tempo_device_entry_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* TEMPO_DEVICE_H */
