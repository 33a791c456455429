/* A device library of another ABI version (tests/test_rollout.cpp): tempo must refuse it before opening. */
#include "control/tempo_device.h"

static const tempo_device_api api = {TEMPO_DEVICE_ABI + 1, "a device from the future", 0, 0, 0, 0, 0, 0, 0};

const tempo_device_api* tempo_device_entry(void) { return &api; }
