// Rates and periods, from one place (STYLE.md, habit 4). Time is integer ticks of the control period.
#pragma once

#include <cstdint>

namespace tempo {

struct Rates {
  int control_hz = 1000;   // control loop and recording rate
  int plant_substeps = 4;  // plant integration substeps per control tick (4 kHz, see README "Simulator")

  double control_period_s() const { return 1.0 / control_hz; }
  double substep_s() const { return control_period_s() / plant_substeps; }
  double TickToSeconds(int64_t tick) const { return static_cast<double>(tick) / control_hz; }
  int64_t SecondsToTicks(double s) const { return static_cast<int64_t>(s * control_hz + 0.5); }
};

// The model's clock: the model is stepped every ticks_per_step() control ticks, and learns to predict the
// primary's response lookahead_steps model steps (lookahead_s()) after the replica's response it is given.
// Defaults are the paper's: 1 kHz logs, a 50 Hz model, 20 ms look-ahead. Written into datasets and model
// artifacts, so that tempo-run steps a model at the rate it was trained for.
struct ModelRates {
  int control_hz = 1000;
  int model_hz = 50;
  int lookahead_steps = 1;

  // 0 when control_hz is not a multiple of model_hz (such rates are refused where they are read).
  int ticks_per_step() const {
    return model_hz > 0 && control_hz % model_hz == 0 ? control_hz / model_hz : 0;
  }
  double model_period_s() const { return 1.0 / model_hz; }
  double lookahead_s() const { return static_cast<double>(lookahead_steps) / model_hz; }
  int lookahead_ticks() const { return lookahead_steps * ticks_per_step(); }
};

}  // namespace tempo
