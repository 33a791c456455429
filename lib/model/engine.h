// The real-time inference engine: one model step of a trained model (model/artifact.h) in float32, with
// every buffer allocated at construction. Step() allocates nothing and throws nothing, so that it can run in
// the 1 kHz control loop of tempo-run; it computes what torch.nn.LSTM and torch.nn.Linear compute:
//   gates = W_ih x + b_ih + W_hh h + b_hh,  (i, f, g, o) = (sigmoid, sigmoid, tanh, sigmoid)(gates)
//   c = f * c + i * g,  h = o * tanh(c),    y = W_fc h_last + b_fc
// with the commands entering where the variant says (model/model_spec.h). The state starts at zero, as in
// training, and is kept from step to step until Reset(). The loops are model/lstm_kernel.h's: the fused
// matrix [W_ih W_hh] in register-sized row blocks, vectorised for AVX-512 or AVX2 where the CPU has them.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

#include "model/artifact.h"
#include "model/lstm_kernel.h"

namespace tempo::model {

// Allocates on 64-byte (cache-line) boundaries, so that the kernels' vector loads of the weights never
// straddle two lines.
template <typename T>
struct CacheLineAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlign{64};
  CacheLineAllocator() = default;
  template <typename U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}  // NOLINT(google-explicit-constructor)
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlign)); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, kAlign); }
  template <typename U>
  bool operator==(const CacheLineAllocator<U>&) const {
    return true;
  }
  template <typename U>
  bool operator!=(const CacheLineAllocator<U>&) const {
    return false;
  }
};

class LstmEngine {
 public:
  // `kernels`: nullptr picks the fastest the CPU runs (tests pass each of AvailableKernels()).
  explicit LstmEngine(const ModelArtifact& model, const Kernels* kernels = nullptr);

  // Zero hidden and cell state of every layer.
  void Reset();

  // One step in normalised units: `response` has spec.response_features values, `task_one_hot` spec.tasks.
  // `phase`: the phase input of a model with one (model_spec.h), else unused. Returns the normalised outputs
  // (spec.fc_outputs() values: output_features per step of the chunk), valid until the next call.
  const float* StepNormalised(const float* response, float time, const float* task_one_hot,
                              float phase = 0.0f);

  // One step in the units of the dataset: the replica's response, the completion-time command in seconds
  // and the task's index (the phase of a model with one from the steps since Reset()); writes the predicted
  // primary response in its units to `out` (spec.fc_outputs() values: the chunk's steps one after the other).
  void Step(const double* response, double time_command_s, int task_index, double* out);

  const ModelSpec& spec() const { return spec_; }
  const data::Normalisation& normalisation() const { return norm_; }
  const char* kernels_name() const { return kernels_->name; }
  // Bytes of weights a step reads (the blocked [W_ih W_hh] of every layer).
  std::size_t weight_bytes() const { return weights_.size() * sizeof(float); }
  // The hidden state (output) of LSTM layer `l` after the last step, spec.hidden values.
  const float* LayerOutput(int l) const;

 private:
  struct Layer {
    std::size_t w_at = 0;     // where [W_ih W_hh], blocked as `plan` says, starts in weights_
    std::vector<float> bias;  // b_ih + b_hh (padded)
    std::vector<float> z;     // the layer's input then its own h (the recurrent input)
    std::vector<float> c, gates;
    int input = 0;  // width of the layer's input part of z
    BlockPlan plan;
  };

  ModelSpec spec_;
  data::Normalisation norm_;
  const Kernels* kernels_;
  std::vector<Layer> layers_;
  // Every layer's weights, one after the other in the order a step reads them, so that the step streams one
  // run of memory (the hardware prefetcher is not restarted at each layer).
  std::vector<float, CacheLineAllocator<float>> weights_;
  std::vector<float> fc_w_, fc_b_, out_, response_, task_;
  ModelRates rates_;
  int64_t steps_ = 0;  // since Reset(), for the phase
};

}  // namespace tempo::model
