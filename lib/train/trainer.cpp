#include "train/trainer.h"

#include <dlfcn.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/random.h"
#include "core/stop_signal.h"
#include "data/hdf5.h"
#include "train/lstm_module.h"

namespace tempo::train {

namespace {

// The run folder's files (the layout in trainer.h), each named once.
constexpr const char* kCheckpointLast = "checkpoint_last.h5";
constexpr const char* kCheckpointBest = "checkpoint_best.h5";
constexpr const char* kLog = "log.csv";
constexpr const char* kModel = "model.h5";
constexpr const char* kModelBest = "model_best.h5";
constexpr const char* kSnapshots = "snapshots";

constexpr const char* kCheckpointKind = "checkpoint";
constexpr int64_t kCheckpointVersion = 1;
constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kEpsilon = 1e-8;  // PyTorch's Adam defaults

// A sequence in normalised float32, ready for batching.
struct Normalised {
  std::vector<float> x, y;  // [length, F] and [length, F x chunk_steps], row-major
  float time = 0.0f;
  int task = 0;
  int64_t length = 0;
  double step_s = 0.0, time_command_s = 1.0;  // for the phase input
};

// Step k's targets are those of steps k, k + 1, ..., k + chunk_steps - 1 (the action chunk), the last
// step's past the sequence's end.
std::vector<Normalised> NormaliseSplit(const data::Dataset& d, bool validation, int chunk_steps) {
  std::vector<Normalised> out;
  const data::Normalisation& n = d.normalisation;
  for (const data::Sequence& s : d.sequences) {
    if (s.validation != validation) continue;
    Normalised z;
    z.length = s.length();
    z.time = static_cast<float>(n.Time(s.time_command_s));
    z.task = s.task_index;
    z.time_command_s = s.time_command_s;
    z.step_s = d.rates.StepSeconds(s.time_command_s);
    const auto F = static_cast<int>(s.inputs.cols()), O = static_cast<int>(s.targets.cols());
    z.x.resize(static_cast<size_t>(z.length * F));
    const int64_t row = static_cast<int64_t>(O) * chunk_steps;
    z.y.resize(static_cast<size_t>(z.length * row));
    for (int64_t k = 0; k < z.length; ++k) {
      for (int f = 0; f < F; ++f)
        z.x[static_cast<size_t>(k * F + f)] = static_cast<float>(n.Input(f, s.inputs(k, f)));
      for (int j = 0; j < chunk_steps; ++j) {
        const int64_t t = std::min<int64_t>(k + j, z.length - 1);
        for (int f = 0; f < O; ++f)
          z.y[static_cast<size_t>(k * row + j * O + f)] = static_cast<float>(n.Target(f, s.targets(t, f)));
      }
    }
    out.push_back(std::move(z));
  }
  return out;
}

struct Batch {
  torch::Tensor x, time, task, y, mask;
};

// Windows of the chosen sequences from the chosen starts, `steps` long; past a sequence's end the last sample
// is held (pad "hold", learnt) or masked out (pad "mask"). With the phase input, each step's phase (from the
// sequence's start, as at run time) follows its response.
Batch MakeBatch(const std::vector<Normalised>& seqs, const std::vector<size_t>& which,
                const std::vector<int64_t>& starts, int64_t steps, bool hold, const model::ModelSpec& spec) {
  const auto B = static_cast<int64_t>(which.size());
  const int64_t R = spec.response_features, F = R + (spec.phase_input ? 1 : 0), O = spec.fc_outputs(),
                K = spec.tasks;
  std::vector<float> x(static_cast<size_t>(B * steps * F)), y(static_cast<size_t>(B * steps * O)),
      mask(static_cast<size_t>(B * steps)), time(static_cast<size_t>(B)),
      task(static_cast<size_t>(B * K), 0.0f);
  for (int64_t b = 0; b < B; ++b) {
    const Normalised& s = seqs[which[static_cast<size_t>(b)]];
    const int64_t start = starts[static_cast<size_t>(b)];
    for (int64_t t = 0; t < steps; ++t) {
      const int64_t k = std::min(start + t, s.length - 1);
      const bool real = start + t < s.length;
      std::memcpy(&x[static_cast<size_t>((b * steps + t) * F)], &s.x[static_cast<size_t>(k * R)],
                  sizeof(float) * R);
      if (spec.phase_input)
        x[static_cast<size_t>((b * steps + t) * F + R)] =
            static_cast<float>(model::PhaseAt(start + t, s.step_s, s.time_command_s));
      std::memcpy(&y[static_cast<size_t>((b * steps + t) * O)], &s.y[static_cast<size_t>(k * O)],
                  sizeof(float) * O);
      mask[static_cast<size_t>(b * steps + t)] = (real || hold) ? 1.0f : 0.0f;
    }
    time[static_cast<size_t>(b)] = s.time;
    task[static_cast<size_t>(b * K + s.task)] = 1.0f;
  }
  Batch batch;
  batch.x = torch::from_blob(x.data(), {B, steps, F}, torch::kFloat32).clone();
  batch.y = torch::from_blob(y.data(), {B, steps, O}, torch::kFloat32).clone();
  batch.mask = torch::from_blob(mask.data(), {B, steps, 1}, torch::kFloat32).clone();
  batch.time = torch::from_blob(time.data(), {B, 1}, torch::kFloat32).clone();
  batch.task = torch::from_blob(task.data(), {B, K}, torch::kFloat32).clone();
  return batch;
}

// Masked mean of the squared error over real steps and output features.
torch::Tensor MaskedMse(const torch::Tensor& out, const torch::Tensor& y, const torch::Tensor& mask) {
  return ((out - y).pow(2) * mask).sum() / (mask.sum() * out.size(2));
}

double EvaluateLoss(VariantLstm& module, const std::vector<Normalised>& seqs, int batch_size) {
  torch::NoGradGuard no_grad;
  double sum = 0.0, count = 0.0;
  for (size_t first = 0; first < seqs.size(); first += static_cast<size_t>(batch_size)) {
    std::vector<size_t> which;
    int64_t steps = 0;
    for (size_t i = first; i < std::min(seqs.size(), first + static_cast<size_t>(batch_size)); ++i) {
      which.push_back(i);
      steps = std::max(steps, seqs[i].length);
    }
    const Batch b =
        MakeBatch(seqs, which, std::vector<int64_t>(which.size(), 0), steps, false, module->spec());
    const torch::Tensor out = module->forward(b.x, b.time, b.task);
    sum += ((out - b.y).pow(2) * b.mask).sum().item<double>();
    count += b.mask.sum().item<double>() * static_cast<double>(out.size(2));
  }
  return sum / count;
}

model::ModelSpec SpecOf(const TrainConfig& c, const data::Dataset& d) {
  model::ModelSpec s;
  s.variant = c.variant;
  s.layers = c.layers;
  s.hidden = c.hidden;
  s.response_features = static_cast<int>(d.input_names.size());
  s.output_features = static_cast<int>(d.target_names.size());
  s.tasks = static_cast<int>(d.tasks.size());
  s.chunk_steps = c.chunk_steps;
  s.phase_input = c.phase_input;
  return s;
}

// The settings a resumed run must share with the run it continues (iterations and intervals may change).
// A remedy left off is left out, so that checkpoints from before it existed still resume.
nlohmann::json Identity(const TrainConfig& c) {
  nlohmann::json j = TrainConfigToJson(c);
  for (const char* k : {"iterations", "validation_every", "checkpoint_every", "snapshot_every", "threads"})
    j.erase(k);
  for (const char* k : {"input_noise", "first_window_fraction", "ema_decay"})
    if (j[k].get<double>() == 0.0) j.erase(k);
  if (c.chunk_steps == 1) j.erase("chunk_steps");
  if (j["input_noise_by_quantity"].empty()) j.erase("input_noise_by_quantity");
  if (!c.phase_input) j.erase("phase_input");
  return j;
}

// Gaussian noise of standard deviation sd[f] on the first sd.size() features of every step of `x` (the
// response, not the phase), from a generator seeded by the training seed and the iteration (Box-Muller on
// SplitMix64), so that a resumed run draws what the first would have.
void AddInputNoise(torch::Tensor& x, const std::vector<double>& sd, int64_t seed, int64_t iteration) {
  const auto noisy = static_cast<int64_t>(sd.size());
  uint64_t state = SplitMix64(static_cast<uint64_t>(seed) ^ SplitMix64(static_cast<uint64_t>(iteration)));
  float* v = x.data_ptr<float>();
  const int64_t width = x.size(2), n = x.numel() / width * noisy;
  auto at = [&](int64_t e) -> float& { return v[e / noisy * width + e % noisy]; };
  constexpr double kTwoPi = 6.283185307179586;
  for (int64_t i = 0; i < n; i += 2) {
    const double u1 = 1.0 - SplitMixUniform(state), u2 = SplitMixUniform(state);
    const double r = std::sqrt(-2.0 * std::log(u1));
    at(i) += static_cast<float>(sd[static_cast<size_t>(i % noisy)] * r * std::cos(kTwoPi * u2));
    if (i + 1 < n)
      at(i + 1) += static_cast<float>(sd[static_cast<size_t>((i + 1) % noisy)] * r * std::sin(kTwoPi * u2));
  }
}

struct LogRow {
  int64_t iteration;
  double train_loss, validation_loss, elapsed_s;
};

struct State {
  int64_t step = 0;
  uint64_t rng = 0;
  double best_validation = std::numeric_limits<double>::infinity();
  int64_t best_iteration = 0;
  double elapsed_s = 0.0;  // training time before this process
  std::vector<LogRow> log;
  // The train losses since the last log row: a resumed run's next row is the mean of the whole interval.
  double interval_sum = 0.0;
  int64_t interval_count = 0;
};

std::string WeightPath(const std::string& group, const std::string& name) {
  const size_t dot = name.find('.');
  return group + "/" + name.substr(0, dot) + "/" + name.substr(dot + 1);
}

void WriteTensor(h5::Writer& w, const std::string& path, const torch::Tensor& t) {
  const torch::Tensor d = t.detach().to(torch::kFloat64).contiguous();
  if (d.dim() == 2) {
    w.WriteMatrix(path, d.data_ptr<double>(), d.size(0), d.size(1));
  } else {
    w.WriteVector(path, std::vector<double>(d.data_ptr<double>(), d.data_ptr<double>() + d.numel()));
  }
}

void ReadTensor(const h5::Reader& r, const std::string& path, torch::Tensor& into) {
  std::vector<double> v;
  if (into.dim() == 2) {
    v = r.ReadMatrix(path, into.size(1)).data;
  } else {
    v = r.ReadVector(path, into.numel());
  }
  if (static_cast<int64_t>(v.size()) != into.numel())
    throw DataError(r.path(), path,
                    "expected " + std::to_string(into.numel()) + " values, got " + std::to_string(v.size()));
  // A checkpoint is read as if a stranger wrote it: tempo never saves a non-finite weight or moment (a
  // diverged loss stops the run before its checkpoint), so one here is a damaged file.
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw DataError(r.path(), path,
                      "non-finite value " + std::to_string(v[i]) + " at element " + std::to_string(i) +
                          ": a damaged checkpoint; remove it, or run without --resume");
  torch::NoGradGuard no_grad;
  into.copy_(torch::from_blob(v.data(), into.sizes(), torch::kFloat64).to(torch::kFloat32));
}

// OpenBLAS runs single-threaded under torch's own threads (two thread pools on two cores were 2.5x slower,
// measured). The tools' allocator settings (core/tool_main.cpp) matter as much: without them the large
// activations were page-faulted in again every iteration.
void TuneForTraining() {
  using SetThreads = void (*)(int);
  if (auto* set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(1);
}

class Trainer {
 public:
  Trainer(const TrainConfig& c, const data::Dataset& d, const TrainOptions& o)
      : config_(c), dataset_(d), options_(o), spec_(SpecOf(c, d)), module_(nullptr) {
    TuneForTraining();
    if (c.threads > 0) torch::set_num_threads(c.threads);
    torch::manual_seed(static_cast<uint64_t>(c.seed));
    module_ = VariantLstm(spec_, c.lstm);
    for (const auto& p : module_->named_parameters()) {
      names_.push_back(p.key());
      params_.push_back(p.value());
      m_.push_back(torch::zeros_like(p.value()));
      v_.push_back(torch::zeros_like(p.value()));
    }
    if (c.ema_decay > 0.0) {
      // The average lives in a module of its own, so that it is evaluated and exported as a model is.
      ema_module_ = VariantLstm(spec_, c.lstm);
      torch::NoGradGuard no_grad;
      const auto ema_params = ema_module_->named_parameters();
      for (size_t i = 0; i < names_.size(); ++i) {
        ema_.push_back(ema_params[names_[i]]);
        ema_.back().copy_(params_[i]);
      }
    }
    train_ = NormaliseSplit(d, false, c.chunk_steps);
    validation_ = NormaliseSplit(d, true, c.chunk_steps);
    if (train_.empty())
      throw DataError(o.dataset_file, "/sequences/validation", "no training sequence in the dataset");
    if (validation_.empty())
      throw DataError(o.dataset_file, "/sequences/validation", "no validation sequence in the dataset");
    state_.rng = static_cast<uint64_t>(c.seed) * 0x9E3779B97F4A7C15ULL + 0x1234567ULL;
    // The noise on each response feature: angles, velocities and torques of the joints, in that order.
    const double range = d.normalisation.hi - d.normalisation.lo;
    for (int f = 0; f < spec_.response_features; ++f) {
      const double by = f < 3 ? c.input_noise_q : f < 6 ? c.input_noise_dq : c.input_noise_tau;
      noise_sd_.push_back((by >= 0.0 ? by : c.input_noise) * range);
    }
    if (std::all_of(noise_sd_.begin(), noise_sd_.end(), [](double v) { return v == 0.0; })) noise_sd_.clear();
  }

  TrainResult Run() {
    if (options_.resume) Resume(Path(kCheckpointLast));
    CreateDirectories(options_.out_dir);

    const StopSignals stop_signals;  // SIGINT/SIGTERM stop the loop after its iteration, checkpointed
    return Loop();
  }

 private:
  std::string Path(const char* name) const {
    return (std::filesystem::path(options_.out_dir) / name).string();
  }

  TrainResult Loop() {
    run_start_ = std::chrono::steady_clock::now();
    const int64_t first_step = state_.step;
    Progress progress("tempo-train " + model::VariantName(config_.variant), config_.iterations,
                      options_.quiet, first_step);
    TrainResult r;
    double last_validation = state_.log.empty() ? std::nan("") : state_.log.back().validation_loss;
    // The first iteration of a run is timed apart: it grows the heap to the working set (page faults).
    double iteration_seconds = 0.0, first_iteration_seconds = 0.0;
    while (state_.step < config_.iterations) {
      const auto i0 = std::chrono::steady_clock::now();
      const double loss = Iteration();
      CheckTrainLoss(loss);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - i0).count();
      (state_.step == first_step ? first_iteration_seconds : iteration_seconds) += seconds;
      ++state_.step;
      state_.interval_sum += loss;
      ++state_.interval_count;
      const bool last = state_.step == config_.iterations;
      if (state_.step % config_.validation_every == 0 || last) last_validation = ValidateAndLog();
      progress.Update(static_cast<long>(state_.step), ProgressNote(loss, last_validation));
      const bool stop = StopRequested() || (options_.stop_after > 0 && state_.step >= options_.stop_after);
      if (config_.snapshot_every > 0 && state_.step % config_.snapshot_every == 0) WriteSnapshot();
      if (state_.step % config_.checkpoint_every == 0 || last || stop)
        WriteCheckpoint(Path(kCheckpointLast), Elapsed());
      if (stop && !last) {
        r.interrupted = StopRequested();
        break;
      }
    }
    // Resumed with --iterations at the checkpoint's step: the loop ran no iteration, but the run still ends
    // with a row at its last iteration.
    if (state_.step == config_.iterations &&
        (state_.log.empty() || state_.log.back().iteration != state_.step)) {
      ValidateAndLog();
      WriteCheckpoint(Path(kCheckpointLast), Elapsed());
    }
    progress.Finish(static_cast<long>(state_.step));
    r.resumed_from = first_step;
    Summarise(r, state_.step - first_step, first_iteration_seconds, iteration_seconds);
    if (r.finished) WriteModels(r);
    return r;
  }

  // Seconds of training over every run of it (resumed runs add theirs).
  double Elapsed() const {
    return state_.elapsed_s +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start_).count();
  }

  // A diverged training stops here, before a checkpoint holds non-finite weights: the last one on disk is
  // the state of a finite loss.
  void CheckTrainLoss(double loss) const {
    if (!std::isfinite(loss))
      throw RuntimeFault("tempo-train " + model::VariantName(config_.variant) + ": the train loss is " +
                         (std::isnan(loss) ? "nan" : "inf") + " at iteration " +
                         std::to_string(state_.step + 1) + " (diverged); " + Path(kCheckpointLast) +
                         " holds the last finite state. Check the dataset, or lower learning_rate");
  }

  // A log row: validation, the mean train loss since the last row, the best weights so far. Returns the
  // validation loss.
  double ValidateAndLog() {
    const double validation = EvaluateLoss(Written(), validation_, config_.batch_size);
    // A non-finite validation loss would never be the best, and the model at the end would have no best
    // weights to be written from.
    if (!std::isfinite(validation))
      throw RuntimeFault("tempo-train " + model::VariantName(config_.variant) + ": the validation loss is " +
                         (std::isnan(validation) ? "nan" : "inf") + " at iteration " +
                         std::to_string(state_.step) + "; " + Path(kCheckpointLast) +
                         " holds the last state before it. Check the dataset's validation split");
    state_.log.push_back({state_.step,
                          state_.interval_count > 0
                              ? state_.interval_sum / static_cast<double>(state_.interval_count)
                              : std::nan(""),
                          validation, Elapsed()});
    state_.interval_sum = 0.0;
    state_.interval_count = 0;
    WriteLog();
    if (validation < state_.best_validation) {
      state_.best_validation = validation;
      state_.best_iteration = state_.step;
      WriteCheckpoint(Path(kCheckpointBest), Elapsed());
    }
    return validation;
  }

  std::string ProgressNote(double loss, double last_validation) const {
    std::ostringstream note;
    note.precision(3);
    note << "loss " << loss << ", validation ";
    if (std::isnan(last_validation)) {
      note << "(at iteration " << config_.validation_every << ")";
    } else {
      note << last_validation;
    }
    return note.str();
  }

  // The result: where the run ended, the last and the best losses, the iterations' timing (`timed`: the
  // iterations this run ran, the first of them timed apart).
  void Summarise(TrainResult& r, int64_t timed, double first_iteration_seconds,
                 double iteration_seconds) const {
    r.iteration = state_.step;
    r.finished = state_.step == config_.iterations;
    if (!state_.log.empty()) {
      r.train_loss = state_.log.back().train_loss;
      r.validation_loss = state_.log.back().validation_loss;
    }
    r.best_validation_loss = state_.best_validation;
    r.best_iteration = state_.best_iteration;
    r.first_iteration_seconds = first_iteration_seconds;
    struct rusage usage {};
    if (getrusage(RUSAGE_SELF, &usage) == 0) r.max_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
    r.seconds_per_iteration =
        timed > 1 ? iteration_seconds / static_cast<double>(timed - 1) : first_iteration_seconds;
  }

  // model.h5 (the last weights) and model_best.h5 (the best, from their checkpoint, read before either is
  // written).
  void WriteModels(TrainResult& r) {
    VariantLstm best(spec_);
    TakeBestWeights(best);
    r.model_file = Path(kModel);
    model::WriteModel(r.model_file, Artifact(r));
    model::ModelArtifact a = Artifact(r);
    a.weights = ExportWeights(best);
    nlohmann::json training = nlohmann::json::parse(a.training_json);
    training["weights"] = "best";
    training["weights_iteration"] = r.best_iteration;
    a.training_json = training.dump();
    model::WriteModel(Path(kModelBest), a);
  }

  double Iteration() {
    const auto B = static_cast<size_t>(config_.batch_size);
    std::vector<size_t> which(B);
    std::vector<int64_t> starts(B, 0);
    int64_t steps = config_.window_steps;
    for (size_t b = 0; b < B; ++b) {
      which[b] = static_cast<size_t>(SplitMixNext(state_.rng) % train_.size());
      const Normalised& s = train_[which[b]];
      if (config_.window_start == WindowStart::kRandom) {
        const int64_t span = std::max<int64_t>(1, s.length - config_.window_steps + 1);
        starts[b] = static_cast<int64_t>(SplitMixNext(state_.rng) % static_cast<uint64_t>(span));
        if (config_.first_window_fraction > 0.0 &&
            SplitMixUniform(state_.rng) < config_.first_window_fraction)
          starts[b] = 0;
      }
      if (config_.window_steps == 0) steps = std::max(steps, s.length);
    }
    Batch batch = MakeBatch(train_, which, starts, steps, config_.pad == Pad::kHold, spec_);
    if (!noise_sd_.empty()) AddInputNoise(batch.x, noise_sd_, config_.seed, state_.step);
    const torch::Tensor out = module_->forward(batch.x, batch.time, batch.task);
    const torch::Tensor loss = MaskedMse(out, batch.y, batch.mask);
    for (auto& p : params_) p.mutable_grad() = torch::Tensor();
    loss.backward();
    AdamStep();
    if (!ema_.empty()) EmaStep();
    return loss.item<double>();
  }

  // PyTorch's Adam (torch.optim.Adam, no weight decay, not amsgrad), written out so that its state is ours
  // to checkpoint.
  void AdamStep() {
    torch::NoGradGuard no_grad;
    const double t = static_cast<double>(state_.step + 1);
    const double bias1 = 1.0 - std::pow(kBeta1, t), bias2 = 1.0 - std::pow(kBeta2, t);
    const double step_size = config_.learning_rate / bias1;
    for (size_t i = 0; i < params_.size(); ++i) {
      const torch::Tensor& g = params_[i].grad();
      if (!g.defined()) continue;
      m_[i].mul_(kBeta1).add_(g, 1.0 - kBeta1);
      v_[i].mul_(kBeta2).addcmul_(g, g, 1.0 - kBeta2);
      const torch::Tensor denom = (v_[i].sqrt() / std::sqrt(bias2)).add_(kEpsilon);
      params_[i].addcdiv_(m_[i], denom, -step_size);
    }
  }

  // The moving average after the Adam step of iteration state_.step + 1 (config's ema_decay).
  void EmaStep() {
    torch::NoGradGuard no_grad;
    const double n = static_cast<double>(state_.step + 1);
    const double d = std::min(config_.ema_decay, (1.0 + n) / (10.0 + n));
    for (size_t i = 0; i < ema_.size(); ++i) ema_[i].mul_(d).add_(params_[i], 1.0 - d);
  }

  // The module whose weights are the models written and the validation loss: the average where it is on.
  VariantLstm& Written() { return ema_.empty() ? module_ : ema_module_; }
  // Where a checkpoint keeps those weights.
  const char* WrittenGroup() const { return ema_.empty() ? "/weights" : "/ema"; }

  void WriteCheckpoint(const std::string& path, double elapsed_s) {
    h5::Writer w = h5::Writer::Create(path);
    h5::WriteHeader(w, kCheckpointKind, kCheckpointVersion);
    w.SetAttr("/", "step", state_.step);
    int64_t rng = 0;
    std::memcpy(&rng, &state_.rng, sizeof rng);
    w.SetAttr("/", "sampler_state", rng);
    w.SetAttr("/", "best_validation_loss", state_.best_validation);
    w.SetAttr("/", "best_iteration", state_.best_iteration);
    w.SetAttr("/", "elapsed_s", elapsed_s);
    w.SetAttr("/", "interval_train_loss_sum", state_.interval_sum);
    w.SetAttr("/", "interval_iterations", state_.interval_count);
    w.SetAttr("/", "identity", Identity(config_).dump());
    w.SetAttr("/", "dataset_sha256", options_.dataset_sha256);
    for (size_t i = 0; i < params_.size(); ++i) {
      WriteTensor(w, WeightPath("/weights", names_[i]), params_[i]);
      WriteTensor(w, WeightPath("/adam_m", names_[i]), m_[i]);
      WriteTensor(w, WeightPath("/adam_v", names_[i]), v_[i]);
      if (!ema_.empty()) WriteTensor(w, WeightPath("/ema", names_[i]), ema_[i]);
    }
    std::vector<double> log;
    for (const LogRow& row : state_.log)
      log.insert(log.end(),
                 {static_cast<double>(row.iteration), row.train_loss, row.validation_loss, row.elapsed_s});
    w.WriteMatrix("/log", log.data(), static_cast<int64_t>(state_.log.size()), 4);
    w.Commit();
  }

  static h5::Reader OpenCheckpoint(const std::string& path) {
    h5::Reader r = h5::Reader::Open(path);
    h5::CheckHeader(r, kCheckpointKind, kCheckpointVersion);
    return r;
  }

  // The best weights, from checkpoint_best.h5, which must be of the best iteration this run recorded.
  void TakeBestWeights(VariantLstm& module) const {
    const std::string path = Path(kCheckpointBest);
    const int64_t step = OpenCheckpoint(path).AttrInt("/", "step");
    if (step != state_.best_iteration)
      throw RuntimeFault("tempo-train " + model::VariantName(config_.variant) + ": " + path +
                         " is of iteration " + std::to_string(step) +
                         ", the best validation was at iteration " + std::to_string(state_.best_iteration) +
                         "; no model written");
    LoadWeightsFrom(path, module);
  }

  void LoadWeightsFrom(const std::string& path, VariantLstm& module) const {
    const h5::Reader r = OpenCheckpoint(path);
    for (auto& p : module->named_parameters()) ReadTensor(r, WeightPath(WrittenGroup(), p.key()), p.value());
  }

  // The end of a run writes model_best.h5 from checkpoint_best.h5: a resume checks it is there, at the best
  // iteration the last checkpoint records, before hours of training rather than after them. A run killed
  // after a new best but before its next checkpoint leaves a best from past the last checkpoint: the resumed
  // run replays those iterations bit for bit and writes that best again (TakeBestWeights checks it did).
  void CheckBestCheckpoint(const std::string& last) const {
    if (state_.best_iteration <= 0) return;
    const std::string best = Path(kCheckpointBest);
    const std::string why = last + " records its best validation at iteration " +
                            std::to_string(state_.best_iteration) +
                            "; copy checkpoint_best.h5 with it, or run without --resume";
    if (!std::filesystem::exists(best)) throw DataError(best, "", "no such file: " + why);
    const h5::Reader r = OpenCheckpoint(best);
    const int64_t step = r.AttrInt("/", "step");
    if ((step != state_.best_iteration && step <= state_.step) ||
        r.AttrString("/", "identity") != Identity(config_).dump() ||
        r.AttrString("/", "dataset_sha256") != options_.dataset_sha256)
      throw DataError(best, "/step", "is from another run (iteration " + std::to_string(step) + "): " + why);
  }

  void Resume(const std::string& path) {
    if (!std::filesystem::exists(path))
      throw DataError(path, "", "no checkpoint to resume from (run without --resume to start)");
    const h5::Reader r = OpenCheckpoint(path);
    const std::string identity = r.AttrString("/", "identity");
    if (identity != Identity(config_).dump())
      throw ConfigError(path, "/identity",
                        "the checkpoint was made with another config: " + identity + ", this config is " +
                            Identity(config_).dump() +
                            " (only iterations, intervals and threads may change)");
    const std::string sha = r.AttrString("/", "dataset_sha256");
    if (sha != options_.dataset_sha256)
      throw DataError(path, "/dataset_sha256",
                      "the checkpoint was trained on another dataset (sha256 " + sha + ", " +
                          options_.dataset_file + " has " + options_.dataset_sha256 + ")");
    state_.step = r.AttrInt("/", "step");
    if (state_.step > config_.iterations)
      throw ConfigError(path, "/step",
                        "the checkpoint is at iteration " + std::to_string(state_.step) +
                            ", past the config's iterations " + std::to_string(config_.iterations));
    const int64_t rng = r.AttrInt("/", "sampler_state");
    std::memcpy(&state_.rng, &rng, sizeof rng);
    state_.best_validation = r.AttrDouble("/", "best_validation_loss");
    state_.best_iteration = r.AttrInt("/", "best_iteration");
    CheckBestCheckpoint(path);
    state_.elapsed_s = r.AttrDouble("/", "elapsed_s");
    // Checkpoints from before these attributes: the next row averages the iterations since the resume.
    if (r.HasAttr("/", "interval_iterations")) {
      state_.interval_sum = r.AttrDouble("/", "interval_train_loss_sum");
      state_.interval_count = r.AttrInt("/", "interval_iterations");
    }
    for (size_t i = 0; i < params_.size(); ++i) {
      ReadTensor(r, WeightPath("/weights", names_[i]), params_[i]);
      ReadTensor(r, WeightPath("/adam_m", names_[i]), m_[i]);
      ReadTensor(r, WeightPath("/adam_v", names_[i]), v_[i]);
      if (!ema_.empty()) ReadTensor(r, WeightPath("/ema", names_[i]), ema_[i]);
    }
    const h5::Matrix log = r.ReadMatrix("/log", 4);
    state_.log.clear();
    for (int64_t i = 0; i < log.rows; ++i)
      state_.log.push_back({static_cast<int64_t>(log.at(i, 0)), log.at(i, 1), log.at(i, 2), log.at(i, 3)});
  }

  void WriteLog() const {
    std::ostringstream s;
    s.precision(9);
    s << "iteration,train_loss,validation_loss,elapsed_s\n";
    for (const LogRow& row : state_.log)
      s << row.iteration << "," << row.train_loss << "," << row.validation_loss << "," << row.elapsed_s
        << "\n";
    WriteTextFileAtomically(Path(kLog), s.str());
  }

  // snapshots/model_<iteration>.h5: the weights now as a model, written before the checkpoint of the same
  // iteration, so that a resumed run has every snapshot up to its checkpoint (a later one it writes again,
  // the same bytes).
  void WriteSnapshot() {
    TrainResult r;
    r.iteration = state_.step;
    r.train_loss = r.validation_loss = std::nan("");  // null in the model: no log row at this iteration
    if (!state_.log.empty() && state_.log.back().iteration == state_.step) {
      r.train_loss = state_.log.back().train_loss;
      r.validation_loss = state_.log.back().validation_loss;
    }
    r.best_validation_loss = state_.best_validation;
    r.best_iteration = state_.best_iteration;
    CreateDirectories(Path(kSnapshots));
    char name[32];
    std::snprintf(name, sizeof name, "%s/model_%07lld.h5", kSnapshots, static_cast<long long>(state_.step));
    model::WriteModel(Path(name), Artifact(r));
  }

  model::ModelArtifact Artifact(const TrainResult& r) {
    model::ModelArtifact a;
    a.spec = spec_;
    a.rates = dataset_.rates;
    a.normalisation = dataset_.normalisation;
    a.input_names = dataset_.input_names;
    a.target_names = dataset_.target_names;
    a.tasks = dataset_.tasks;
    a.weights = ExportWeights(Written());
    for (const data::Sequence& s : dataset_.sequences) {
      if (s.validation) continue;
      std::vector<double>& times = a.trained_times[dataset_.tasks[static_cast<size_t>(s.task_index)]];
      if (std::find(times.begin(), times.end(), s.time_command_s) == times.end())
        times.push_back(s.time_command_s);
    }
    for (auto& [task, times] : a.trained_times) std::sort(times.begin(), times.end());
    a.dataset = options_.dataset_file;
    a.dataset_sha256 = options_.dataset_sha256;
    a.config_json = options_.config_json;
    a.training_json = nlohmann::json{{"iterations", r.iteration},
                                     {"weights", ema_.empty() ? "last" : "last, averaged"},
                                     {"weights_iteration", r.iteration},
                                     {"train_loss", r.train_loss},
                                     {"validation_loss", r.validation_loss},
                                     {"best_validation_loss", r.best_validation_loss},
                                     {"best_iteration", r.best_iteration},
                                     {"training_sequences", train_.size()},
                                     {"validation_sequences", validation_.size()}}
                          .dump();
    return a;
  }

  const TrainConfig& config_;
  const data::Dataset& dataset_;
  const TrainOptions& options_;
  model::ModelSpec spec_;
  VariantLstm module_;
  std::vector<std::string> names_;
  std::vector<torch::Tensor> params_, m_, v_;
  VariantLstm ema_module_{nullptr};
  std::vector<torch::Tensor> ema_;  // ema_module_'s parameters in params_' order; empty = no average
  std::vector<Normalised> train_, validation_;
  std::vector<double> noise_sd_;  // per response feature, normalised units; empty = no noise
  State state_;
  std::chrono::steady_clock::time_point run_start_;  // this run's (Loop), for Elapsed
};

}  // namespace

std::vector<std::string> OutputNames() {
  return {kCheckpointLast, kCheckpointBest, kLog, kModel, kModelBest, std::string(kSnapshots) + "/"};
}

TrainResult Train(const TrainConfig& config, const data::Dataset& dataset, const TrainOptions& options) {
  // libtorch's errors (an allocation of a model too large for the memory among them) carry a C++ stack
  // trace over many lines: the tool's error is the first line of the message.
  try {
    return Trainer(config, dataset, options).Run();
  } catch (const c10::Error& e) {
    const std::string what = e.what_without_backtrace();
    throw RuntimeFault("libtorch: " + what.substr(0, what.find('\n')));
  }
}

double ValidationLoss(const model::ModelArtifact& model, const data::Dataset& dataset) {
  VariantLstm module(model.spec);
  ImportWeights(module, model.weights, model.dataset);
  data::Dataset d = dataset;
  d.normalisation = model.normalisation;
  return EvaluateLoss(module, NormaliseSplit(d, true, model.spec.chunk_steps), 100);
}

}  // namespace tempo::train
