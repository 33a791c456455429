// The four LSTM variants of the paper (section III-B, docs/design.md "Models"): a stack of LSTM layers and
// one fully connected layer that map the replica's response plus a completion-time command (S) and a task
// command (T, one-hot) to the primary's response lookahead_steps later. The variants differ only in where
// the commands enter: I = with the response into the first LSTM layer, L = concatenated to the input of
// the last LSTM layer.
//
//   variant  first layer input            last layer extra input
//   SI-TI    response, time, task         -
//   SL-TL    response                     time, task
//   SI-TL    response, time               task
//   SL-TI    response, task               time
//
// Commands are appended in the order time, then task. A variant with an "L" command is two LSTM stacks: the
// lower layers - 1 layers ("lstm") and the last layer ("lstm_last"), whose input is the lower stack's output
// followed by the late commands. SI-TI is one stack of all layers ("lstm").
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tempo::model {

enum class Variant { kSITI, kSLTL, kSITL, kSLTI };

const std::vector<std::string>& VariantNames();  // "SI-TI", "SL-TL", "SI-TL", "SL-TI"
std::string VariantName(Variant v);
// Empty for a name that is not one of VariantNames().
std::optional<Variant> ParseVariant(const std::string& name);

// The phase input's largest value: every training sequence reaches it (its end is the letter's end plus
// prepare's tail), and a rollout goes on for up to twice the command, past any sequence's end.
constexpr double kPhaseCap = 1.1;
// The phase of model step `step` (from 0) of a letter commanded to take `time_command_s`, `step_s` apart.
inline double PhaseAt(int64_t step, double step_s, double time_command_s) {
  const double phase = static_cast<double>(step) * step_s / time_command_s;
  return phase < kPhaseCap ? phase : kPhaseCap;
}

struct ModelSpec {
  Variant variant = Variant::kSITL;
  int layers = 8;
  int hidden = 50;
  int response_features = 9;  // inputs: the replica's angle, velocity, torque
  int output_features = 9;    // outputs: the primary's
  int tasks = 3;              // one-hot width of the task command
  // The action chunk (ACT, Zhao et al. 2023): the model predicts the primary's response at chunk_steps
  // consecutive model steps, lookahead_steps, lookahead_steps + 1, ... ahead, output_features values each,
  // one after the other; 1 = the paper's single step.
  int chunk_steps = 1;
  // The letter's clock (issue "autonomy", remedy 1): the first layer is also given the phase, the time since
  // the start over the completion-time command, min(t / T, kPhaseCap), after the response.
  bool phase_input = false;

  int fc_outputs() const { return output_features * chunk_steps; }

  bool time_first() const { return variant == Variant::kSITI || variant == Variant::kSITL; }
  bool task_first() const { return variant == Variant::kSITI || variant == Variant::kSLTI; }
  int first_input_size() const {
    return response_features + (phase_input ? 1 : 0) + (time_first() ? 1 : 0) + (task_first() ? tasks : 0);
  }
  int late_command_size() const { return (time_first() ? 0 : 1) + (task_first() ? 0 : tasks); }
  bool split() const { return late_command_size() > 0; }
  int lower_layers() const { return split() ? layers - 1 : layers; }
  // Input width of LSTM layer l (0-based).
  int layer_input_size(int l) const;
  // Empty when the sizes can make this variant, else what is wrong (e.g. fewer than 2 layers for an L
  // variant).
  std::string Problem() const;
};

}  // namespace tempo::model
