#include "prepare/prepare.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "core/error.h"
#include "core/random.h"

namespace tempo::prepare {

namespace {

// Portable seeded shuffle (std::shuffle's result differs between standard libraries).
template <typename T>
void Shuffle(std::vector<T>& v, uint64_t& state) {
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[SplitMixNext(state) % i]);
}

bool Moved(const data::Demonstration& d, Eigen::Index i, Eigen::Index ref, double threshold) {
  for (int j = 0; j < 3; ++j)
    if (std::abs(d.replica.q_rad(i, j) - d.replica.q_rad(ref, j)) > threshold ||
        std::abs(d.primary.q_rad(i, j) - d.primary.q_rad(ref, j)) > threshold)
      return true;
  return false;
}

void ResponseRow(const data::RobotTrace& r, Eigen::Index i, double* out) {
  for (int j = 0; j < 3; ++j) {
    out[j] = r.q_rad(i, j);
    out[3 + j] = r.dq_radps(i, j);
    out[6 + j] = r.tau_res_Nm(i, j);
  }
}

std::string ConditionName(const std::string& task, double time_s) {
  std::ostringstream s;
  s << task << " at " << time_s << " s";
  return s.str();
}

}  // namespace

void DescribePrepareConfig(Fields& f, PrepareConfig& c) {
  f.Integer("model_hz", c.model_hz, Range::Closed(1, 1000));
  f.Integer("lookahead_steps", c.lookahead_steps, Range::Closed(1, 100));
  f.Integer("phase_offsets", c.phase_offsets, Range::Closed(1, 1000));
  f.Number("rate_reference_s", c.rate_reference_s, Range::Closed(0.0, 60.0));
  f.Number("motion_threshold_rad", c.motion_threshold_rad, Range{0.0, 0.5, true});
  f.Number("lead_s", c.lead_s, Range::Closed(0.0, 10.0));
  f.Number("tail_s", c.tail_s, Range::Closed(0.0, 30.0));
  f.Number("validation_fraction", c.validation_fraction, Range{0.0, 0.5, true});
  int seed = static_cast<int>(c.seed);
  f.Integer("seed", seed, Range::Closed(0, 2147483647));
  c.seed = seed;
  f.Numbers("normalised_range", c.normalised_range, Range::Closed(-10.0, 10.0), 2);
}

PrepareConfig ReadPrepareConfig(JsonReader r) {
  PrepareConfig c;
  FieldReader fields(r);
  DescribePrepareConfig(fields, c);
  if (c.normalised_range.size() != 2)
    r.Fail("normalised_range",
           "expected [lo, hi], got " + std::to_string(c.normalised_range.size()) + " values");
  if (!(c.normalised_range[1] > c.normalised_range[0]))
    r.Fail("normalised_range", "expected lo < hi, got [" + std::to_string(c.normalised_range[0]) + ", " +
                                   std::to_string(c.normalised_range[1]) + "]");
  if (const nlohmann::json* t = r.Raw("tasks", Need::kOptional)) {
    if (!t->is_array() || t->empty())
      r.Fail("tasks", "expected a non-empty array of task names, got " + Excerpt(*t));
    c.tasks.clear();
    for (const auto& e : *t) {
      if (!e.is_string() || e.get<std::string>().empty())
        r.Fail("tasks", "expected task names, got " + Excerpt(e));
      if (std::find(c.tasks.begin(), c.tasks.end(), e.get<std::string>()) != c.tasks.end())
        r.Fail("tasks", "task " + e.get<std::string>() + " appears twice");
      c.tasks.push_back(e.get<std::string>());
    }
  }
  r.Finish();
  return c;
}

PrepareConfig LoadPrepareConfig(const std::string& file) {
  const nlohmann::json j = JsonReader::ParseFile(file);
  return ReadPrepareConfig(JsonReader(j, file));
}

nlohmann::json PrepareConfigToJson(const PrepareConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  FieldWriter fields(j);
  PrepareConfig copy = c;
  DescribePrepareConfig(fields, copy);
  j["tasks"] = c.tasks;
  return j;
}

data::Dataset Prepare(const data::Recording& rec, const PrepareConfig& c, const std::string& file) {
  return Prepare({{&rec, file}}, c);
}

namespace {

// The demonstrations of every input in order, each with its file, its group in the recording and its name
// (the group, prefixed with the file's path when there are several inputs).
struct Gathered {
  std::vector<const data::Demonstration*> demos;
  std::vector<const std::string*> file_of;
  std::vector<std::string> groups, names;
  // A demonstration's field, for errors: its path in its file.
  std::string FieldOf(size_t i, const std::string& key) const {
    return "/data/" + groups[i] + (key.empty() ? "" : "/" + key);
  }
};

Gathered Gather(const std::vector<PrepareInput>& inputs) {
  const data::Recording& rec = *inputs.front().recording;
  Gathered g;
  for (const PrepareInput& in : inputs) {
    if (in.recording->rate_hz != rec.rate_hz)
      throw DataError(in.file, "/rate_hz",
                      "recorded at " + std::to_string(in.recording->rate_hz) + " Hz, but " +
                          inputs.front().file + " at " + std::to_string(rec.rate_hz) +
                          " Hz; the inputs of one dataset need one rate");
    for (size_t k = 0; k < in.recording->demos.size(); ++k) {
      const data::Demonstration& d = in.recording->demos[k];
      const std::string group = d.group.empty() ? "demo_" + std::to_string(k) : d.group;
      g.demos.push_back(&d);
      g.file_of.push_back(&in.file);
      g.groups.push_back(group);
      g.names.push_back(inputs.size() > 1 ? in.file + ":" + group : group);
    }
  }
  return g;
}

// The dataset's rates: the recording's control rate, the config's model rate, look-ahead and reference.
// Throws DataError when the recording's rate is no multiple of the model's or too low for the phases.
ModelRates DatasetRates(int64_t rate_hz, const PrepareConfig& c, const std::string& file) {
  ModelRates rates;
  rates.control_hz = static_cast<int>(rate_hz);
  rates.model_hz = c.model_hz;
  rates.lookahead_steps = c.lookahead_steps;
  rates.rate_reference_s = c.rate_reference_s;
  const int factor = rates.ticks_per_step();
  if (factor <= 0)
    throw DataError(file, "/rate_hz",
                    "recorded at " + std::to_string(rate_hz) + " Hz, which is not a multiple of model_hz " +
                        std::to_string(c.model_hz) + " Hz; resample the logs to a multiple first");
  if (c.phase_offsets > factor)
    throw DataError(file, "/rate_hz",
                    std::to_string(c.phase_offsets) + " phase offsets need a recording of at least " +
                        std::to_string(c.phase_offsets * c.model_hz) + " Hz for a " +
                        std::to_string(c.model_hz) + " Hz model, got " + std::to_string(rate_hz) +
                        " Hz; lower phase_offsets to " + std::to_string(factor) + " or less");
  return rates;
}

// The validation split, by demonstration and per condition (task x command): validation_fraction of each,
// at least one in each split, shuffled by the config's seed.
std::vector<bool> SplitValidation(const Gathered& g, const PrepareConfig& c) {
  std::map<std::pair<std::string, double>, std::vector<size_t>> conditions;
  for (size_t i = 0; i < g.demos.size(); ++i) {
    const auto& d = *g.demos[i];
    if (std::find(c.tasks.begin(), c.tasks.end(), d.task) == c.tasks.end())
      throw DataError(*g.file_of[i], g.FieldOf(i, "task"),
                      "task '" + d.task + "' is not one of the config's tasks");
    conditions[{d.task, d.commanded_time_s}].push_back(i);
  }
  std::vector<bool> validation(g.demos.size(), false);
  uint64_t rng = static_cast<uint64_t>(c.seed) * 0x2545F4914F6CDD1DULL + 1;
  for (auto& [key, members] : conditions) {
    if (members.size() < 2)
      throw DataError(*g.file_of[members.front()], "/data",
                      "condition " + ConditionName(key.first, key.second) + " has " +
                          std::to_string(members.size()) +
                          " demonstration; each needs at least 2 to appear in both training and validation");
    Shuffle(members, rng);
    const auto n = static_cast<double>(members.size());
    const size_t n_val = std::clamp<size_t>(static_cast<size_t>(std::lround(c.validation_fraction * n)), 1,
                                            members.size() - 1);
    for (size_t k = 0; k < n_val; ++k) validation[members[k]] = true;
  }
  return validation;
}

// Demonstration i, trimmed to its motion (lead_s before, tail_s after), at each phase offset: a sequence of
// model steps pairing the replica's response with the primary's one look-ahead later.
void AppendSequences(const Gathered& g, size_t i, bool validation, const PrepareConfig& c,
                     data::Dataset& out) {
  const data::Demonstration& d = *g.demos[i];
  const std::string& in_file = *g.file_of[i];
  const std::string group = g.FieldOf(i, "");
  const auto rate_hz = static_cast<double>(out.rates.control_hz);
  const auto lead = static_cast<Eigen::Index>(std::llround(c.lead_s * rate_hz));
  const auto tail = static_cast<Eigen::Index>(std::llround(c.tail_s * rate_hz));
  const Eigen::Index n = d.size();
  Eigen::Index onset = 0, end = n - 1;
  while (onset < n && !Moved(d, onset, 0, c.motion_threshold_rad)) ++onset;
  while (end > 0 && !Moved(d, end, n - 1, c.motion_threshold_rad)) --end;
  if (onset >= n || end <= onset)
    throw DataError(in_file, group, "no motion (joint angles stay within motion_threshold_rad)");
  // The model step of this demonstration's command (a fraction of ticks at a scaled rate).
  const double T = d.commanded_time_s;
  const double step_ticks = out.rates.StepTicks(T);
  const auto lookahead = static_cast<Eigen::Index>(out.rates.LookaheadTicks(T));
  const Eigen::Index first = std::max<Eigen::Index>(0, onset - lead);
  const Eigen::Index last = std::min<Eigen::Index>(n - 1 - lookahead, end + tail);  // last input sample
  Eigen::Index previous_phase = -1;
  for (int p = 0; p < c.phase_offsets; ++p) {
    // At a scaled rate a fast letter's step may be shorter than phase_offsets ticks: a phase is kept once.
    const auto phase = static_cast<Eigen::Index>(std::floor(p * step_ticks / c.phase_offsets));
    if (phase == previous_phase) continue;
    previous_phase = phase;
    const Eigen::Index start = first + phase;
    if (start > last) continue;
    Eigen::Index steps = 0;
    while (start + out.rates.StepTick(steps, T) <= last) ++steps;
    if (steps < 2) continue;
    data::Sequence s;
    s.demo = g.names[i];
    s.demo_index = static_cast<int64_t>(i);
    s.task_index = static_cast<int>(std::find(c.tasks.begin(), c.tasks.end(), d.task) - c.tasks.begin());
    s.time_command_s = d.commanded_time_s;
    s.phase_ticks = phase;
    s.start_tick = start;
    s.validation = validation;
    s.inputs.resize(steps, data::kResponseFeatures);
    s.targets.resize(steps, data::kResponseFeatures);
    for (Eigen::Index k = 0; k < steps; ++k) {
      const Eigen::Index t = start + out.rates.StepTick(k, T);
      ResponseRow(d.replica, t, s.inputs.row(k).data());
      ResponseRow(d.primary, t + lookahead, s.targets.row(k).data());
    }
    out.sequences.push_back(std::move(s));
  }
  if (out.sequences.empty() || out.sequences.back().demo_index != static_cast<int64_t>(i))
    throw DataError(in_file, group,
                    "too short for one model step after trimming (" + std::to_string(n) + " samples)");
}

// The min-max statistics of the training split, onto the config's normalised range.
data::Normalisation TrainingNormalisation(const std::vector<data::Sequence>& sequences,
                                          const PrepareConfig& c) {
  data::Normalisation norm;
  norm.lo = c.normalised_range[0];
  norm.hi = c.normalised_range[1];
  const double inf = std::numeric_limits<double>::infinity();
  norm.input_min.assign(data::kResponseFeatures, inf);
  norm.input_max.assign(data::kResponseFeatures, -inf);
  norm.target_min = norm.input_min;
  norm.target_max = norm.input_max;
  norm.time_min_s = inf;
  norm.time_max_s = -inf;
  for (const data::Sequence& s : sequences) {
    if (s.validation) continue;
    for (int f = 0; f < data::kResponseFeatures; ++f) {
      norm.input_min[f] = std::min(norm.input_min[f], s.inputs.col(f).minCoeff());
      norm.input_max[f] = std::max(norm.input_max[f], s.inputs.col(f).maxCoeff());
      norm.target_min[f] = std::min(norm.target_min[f], s.targets.col(f).minCoeff());
      norm.target_max[f] = std::max(norm.target_max[f], s.targets.col(f).maxCoeff());
    }
    norm.time_min_s = std::min(norm.time_min_s, s.time_command_s);
    norm.time_max_s = std::max(norm.time_max_s, s.time_command_s);
  }
  return norm;
}

}  // namespace

data::Dataset Prepare(const std::vector<PrepareInput>& inputs, const PrepareConfig& c) {
  if (inputs.empty()) throw std::invalid_argument("Prepare needs at least one recording");
  const Gathered g = Gather(inputs);
  data::Dataset out;
  out.rates = DatasetRates(inputs.front().recording->rate_hz, c, inputs.front().file);
  out.input_names = data::ResponseFeatureNames("replica");
  out.target_names = data::ResponseFeatureNames("primary");
  out.tasks = c.tasks;
  const std::vector<bool> validation = SplitValidation(g, c);
  for (size_t i = 0; i < g.demos.size(); ++i) AppendSequences(g, i, validation[i], c, out);
  out.normalisation = TrainingNormalisation(out.sequences, c);
  return out;
}

}  // namespace tempo::prepare
