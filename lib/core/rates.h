// Rates and periods, from one place (STYLE.md, habit 4). Time is integer ticks of the control period.
#pragma once

#include <cmath>
#include <cstdint>

namespace tempo {

struct Rates {
  int control_hz = 1000;   // control loop and recording rate
  int plant_substeps = 4;  // plant integration substeps per control tick (4 kHz, see docs/simulator.md)

  double control_period_s() const { return 1.0 / control_hz; }
  double substep_s() const { return control_period_s() / plant_substeps; }
  double TickToSeconds(int64_t tick) const { return static_cast<double>(tick) / control_hz; }
  int64_t SecondsToTicks(double s) const { return static_cast<int64_t>(s * control_hz + 0.5); }
};

// The model's clock: the model is stepped every ticks_per_step() control ticks, and learns to predict the
// primary's response lookahead_steps model steps (lookahead_s()) after the replica's response it is given.
// Defaults are the paper's: 1 kHz logs, a 50 Hz model, 20 ms look-ahead. Written into datasets and model
// artifacts, so that tempo-run steps a model at the rate it was trained for.
//
// A rate that scales with the command (rate_reference_s > 0; variable-frequency imitation learning, Masuya,
// Sakaino, Tsuji, arXiv 2411.12310): a letter of T seconds is stepped every ticks_per_step() x T /
// rate_reference_s ticks (a fraction; step n at the tick nearest n times that), so that every letter is as
// many model steps as one of rate_reference_s seconds at model_hz, and the look-ahead is as much of the
// letter at every speed. 0, the paper's, is the fixed rate.
struct ModelRates {
  int control_hz = 1000;
  int model_hz = 50;
  int lookahead_steps = 1;
  double rate_reference_s = 0.0;

  // 0 when control_hz is not a multiple of model_hz (such rates are refused where they are read).
  int ticks_per_step() const {
    return model_hz > 0 && control_hz % model_hz == 0 ? control_hz / model_hz : 0;
  }
  double model_period_s() const { return 1.0 / model_hz; }
  double lookahead_s() const { return static_cast<double>(lookahead_steps) / model_hz; }
  int lookahead_ticks() const { return lookahead_steps * ticks_per_step(); }

  // Control ticks a model step of a letter commanded to take `time_command_s` (ticks_per_step() at the fixed
  // rate).
  double StepTicks(double time_command_s) const {
    return rate_reference_s > 0.0 ? ticks_per_step() * time_command_s / rate_reference_s : ticks_per_step();
  }
  double StepSeconds(double time_command_s) const { return StepTicks(time_command_s) / control_hz; }
  // The tick of model step n, and the look-ahead in ticks, at that command.
  int64_t StepTick(int64_t n, double time_command_s) const {
    return std::llround(static_cast<double>(n) * StepTicks(time_command_s));
  }
  int64_t LookaheadTicks(double time_command_s) const { return StepTick(lookahead_steps, time_command_s); }
};

}  // namespace tempo
