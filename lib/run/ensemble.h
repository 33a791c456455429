// The temporal ensemble of ACT (Zhao et al. 2023) that turns a model's action chunks into one command a
// step. A model with chunk_steps = H predicts, at every model step, the next H steps' commands (the chunk's
// element a is the command of the step a steps later). The command of a step is the weighted mean of every
// prediction of it: those of the last H chunks (fewer at the start), weight exp(-m i) with i = 0 the oldest
// chunk's. m > 0 leans on older predictions (smoother, more open loop), m < 0 on the newest (more feedback),
// m = 0 weighs them equally. With H = 1 the command is the one prediction. Allocates only at construction.
#pragma once

#include <cstdint>
#include <vector>

namespace tempo::run {

class TemporalEnsemble {
 public:
  // `chunk_steps` chunks of `features` values a step each; `m` the weighting.
  TemporalEnsemble(int chunk_steps, int features, double m);

  // Where the next chunk (chunk_steps x features values, its steps one after the other) is to be written.
  double* NextChunk();
  // After the chunk at NextChunk() is written: the command of this step (features values), valid until the
  // next call.
  const double* Command();

 private:
  int chunk_, features_;
  std::vector<double> chunks_;   // the last chunk_ chunks, a ring indexed by step
  std::vector<double> weights_;  // by age, from the oldest
  std::vector<double> command_;
  int64_t steps_ = 0;
};

}  // namespace tempo::run
