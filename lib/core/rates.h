// Rates and periods, from one place (STYLE.md, habit 4). Time is integer ticks of the control period.
#pragma once

#include <cstdint>

namespace tempo {

struct Rates {
  int control_hz = 1000;  // control loop and recording rate
  int plant_substeps = 4;  // plant integration substeps per control tick (4 kHz, see README "Simulator")

  double control_period_s() const { return 1.0 / control_hz; }
  double substep_s() const { return control_period_s() / plant_substeps; }
  double TickToSeconds(int64_t tick) const { return static_cast<double>(tick) / control_hz; }
  int64_t SecondsToTicks(double s) const { return static_cast<int64_t>(s * control_hz + 0.5); }
};

}  // namespace tempo
