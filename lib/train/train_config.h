// tempo-train's config (schemas/train.schema.json). Defaults are the paper's (section III-B): eight LSTM
// layers of 50 units, MSE loss, mini-batches of 100 random sequences, Adam, 12,000 iterations.
//
// What a training window is decides what the model learns about time (docs/design.md, "What the first
// prototype showed"). In autonomous operation the model runs in closed loop from a letter's start, from a
// zero state, for up to about 15 s. The default matches that: whole sequences from their first step
// (window_steps = 0, window_start = "beginning"), a zero initial state, and the sequences of a batch padded
// to the longest by holding their last sample (pad = "hold": the replica at rest and the writer holding
// still, which teaches the model to stay still after the letter). The alternatives are there to measure them:
//   window_steps > 0      windows of that many model steps
//   window_start "random" windows anywhere in their sequence, still from a zero state (the prototype's
//                          random 2 s windows)
//   pad "mask"            past a sequence's end nothing is learnt (excluded from the loss)
//   first_window_fraction with random windows, this share of a batch's windows from the first step (the
//                          start from rest, which random windows rarely hold); 0 = none
//
// input_noise (0 = off, the default) adds Gaussian noise to the replica's response inputs of every training
// batch, its standard deviation that fraction of each feature's normalised range, drawn afresh at every step
// of every iteration (seeded by the seed and the iteration, so a resumed run draws the same). The targets
// stay clean: copying the input stops being the best prediction, and the model must lean on what it
// remembers of the letter (issue "autonomy", remedy 2). Validation losses are of clean inputs.
// input_noise_by_quantity {"q_rad", "dq_radps", "tau_res_Nm"} sets the level of the angles', velocities' or
// torques' noise apart (each defaults to input_noise): which inputs carry the copy shortcut.
//
// chunk_steps > 1 (1, the paper's, is the default) trains an action chunk (ACT, Zhao et al. 2023; issue
// "autonomy", remedy 4): the model predicts the primary's response at chunk_steps consecutive model steps
// from the lookahead on, each step's target the dataset's target that many steps later (past a sequence's
// end its last, the writer at rest), all in the loss. tempo-run executes the chunks with a temporal ensemble
// (run/ensemble.h).
//
// phase_input (off by default) gives the first layer the letter's clock, min(t / T, 1.1) with t the time
// since the sequence's start (a rollout's start), beside the response (issue "autonomy", remedy 1: where the
// model stands in the letter). Random windows get the phase of where they start. No noise on it.
//
// lstm picks the implementation of the LSTM stacks: "fused" (train/fused_lstm.h, the default) or "libtorch"
// (torch::nn::LSTM, the reference). Both compute the same function from the same initial weights.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/config_fields.h"
#include "core/json_reader.h"
#include "model/model_spec.h"

namespace tempo::train {

// Where a training window starts: a sequence's first step, or anywhere in it.
enum class WindowStart { kBeginning, kRandom };
// A batch's sequences past their end: their last sample held, or left out of the loss.
enum class Pad { kHold, kMask };
// Which implementation runs the LSTM stacks: tempo's fused layers (train/fused_lstm.h, the default) or
// torch::nn::LSTM (the reference, for benchmarks and checks). Same parameters, names and initial weights.
enum class LstmBackend { kFused, kLibtorch };

struct TrainConfig {
  model::Variant variant = model::Variant::kSITL;
  int layers = 8;
  int hidden = 50;
  int iterations = 12000;
  int batch_size = 100;
  double learning_rate = 1e-3;
  int window_steps = 0;
  WindowStart window_start = WindowStart::kBeginning;
  Pad pad = Pad::kHold;
  int validation_every = 200;
  int checkpoint_every = 500;
  // Every this many iterations a model of the weights then, snapshots/model_<iteration>.h5, so that the
  // model can be chosen by what it does in the loop (a held-out grid) instead of by its validation loss.
  // 0 (the default) writes none.
  int snapshot_every = 0;
  int64_t seed = 1;
  int threads = 0;  // torch intra-op threads; 0 = torch's default
  LstmBackend lstm = LstmBackend::kFused;
  double first_window_fraction = 0.0;  // of random windows, those from the sequence's first step
  double input_noise = 0.0;  // std of the noise on the response inputs, fraction of the normalised range
  // Per quantity (angles, velocities, torques of the three joints), in place of input_noise; < 0 =
  // input_noise.
  double input_noise_q = -1.0, input_noise_dq = -1.0, input_noise_tau = -1.0;
  int chunk_steps = 1;       // model steps predicted at once (action chunk); 1 = the paper's one step
  bool phase_input = false;  // the letter's clock as an input (model/model_spec.h)
  // An exponential moving average of the weights (Polyak averaging; the EMA model of diffusion policy and
  // ACT's successors): after each Adam step ema = d ema + (1 - d) w, with d = min(ema_decay, (1 + n) /
  // (10 + n)) at iteration n so that the first steps are not held at the initial weights. The models
  // written (model.h5, model_best.h5, snapshots) and the validation loss are the average's; the training
  // itself is unchanged. 0 (the default) is off.
  double ema_decay = 0.0;
};

// `variant`, when given, overrides the config's (tempo-train --variant) before the layers are checked
// against it.
// The config's keys described once (core/config_fields.h): the reader, the writer and the schema test use it.
// `variant` (a --variant may override it) and `input_noise_by_quantity` (written only where set) are read
// and written beside it.
void DescribeTrainConfig(Fields& fields, TrainConfig& c);
TrainConfig ReadTrainConfig(JsonReader reader, std::optional<model::Variant> variant = std::nullopt);
TrainConfig LoadTrainConfig(const std::string& file, std::optional<model::Variant> variant = std::nullopt);
nlohmann::json TrainConfigToJson(const TrainConfig& c);

}  // namespace tempo::train
