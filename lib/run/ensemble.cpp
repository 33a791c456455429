#include "run/ensemble.h"

#include <algorithm>
#include <cmath>

namespace tempo::run {

TemporalEnsemble::TemporalEnsemble(int chunk_steps, int features, double m)
    : chunk_(chunk_steps),
      features_(features),
      chunks_(static_cast<size_t>(chunk_steps) * static_cast<size_t>(chunk_steps * features)),
      command_(static_cast<size_t>(features)) {
  for (int i = 0; i < chunk_; ++i) weights_.push_back(std::exp(-m * i));
}

double* TemporalEnsemble::NextChunk() {
  return &chunks_[static_cast<size_t>((steps_ % chunk_) * chunk_ * features_)];
}

const double* TemporalEnsemble::Command() {
  ++steps_;
  const int n = static_cast<int>(std::min<int64_t>(steps_, chunk_));  // chunks that predict this step
  double total = 0.0;
  // The chunk made a steps ago predicted this step as its element a. The oldest starts the sum (weight 1),
  // so that a single prediction comes out as it went in.
  for (int a = n - 1; a >= 0; --a) {
    const double w = weights_[static_cast<size_t>(n - 1 - a)];
    const double* c =
        &chunks_[static_cast<size_t>(((steps_ - 1 - a) % chunk_) * chunk_ * features_ + a * features_)];
    for (int f = 0; f < features_; ++f) {
      double& v = command_[static_cast<size_t>(f)];
      v = a == n - 1 ? w * c[f] : v + w * c[f];
    }
    total += w;
  }
  for (double& v : command_) v /= total;
  return command_.data();
}

}  // namespace tempo::run
