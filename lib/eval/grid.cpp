#include "eval/grid.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/version.h"
#include "data/recording.h"
#include "eval/grid_io.h"
#include "record/recorder.h"

namespace tempo::eval {

namespace {

std::string TimeLabel(double t) {
  std::ostringstream s;
  s << t;
  return s.str();
}

std::vector<double> AllTimes(const EvaluateConfig& c) {
  std::vector<double> t = c.completion_times_s;
  t.insert(t.end(), c.extrapolation_times_s.begin(), c.extrapolation_times_s.end());
  return t;
}

std::vector<double> ReadTimes(JsonReader& r, const char* key, std::vector<double>& out, bool allow_empty) {
  r.Read(key, out, Need::kOptional, Range{0.0, 60.0, true}, allow_empty ? 0 : 1);
  for (size_t i = 0; i < out.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (out[i] == out[j]) r.Fail(key, "command " + TimeLabel(out[i]) + " s appears twice");
  return out;
}

}  // namespace

void DescribeEvaluateConfig(Fields& f, EvaluateConfig& c) {
  f.Integer("trials", c.trials, Range::Closed(1, 1000));
  int seed = static_cast<int>(c.seed);
  f.Integer("seed", seed, Range::Closed(0, 2147483647));
  c.seed = seed;
  f.Object("perturbation", [&](Fields& p) {
    p.Number("start_pose_rad", c.perturbation.start_pose_rad, Range::Closed(0.0, 0.2));
    p.Number("friction_fraction", c.perturbation.friction_fraction, Range::Closed(0.0, 0.9));
    p.Number("encoder_noise_rad", c.perturbation.encoder_noise_rad, Range::Closed(0.0, 0.01));
  });
  f.Boolean("keep_rollouts", c.keep_rollouts);
}

EvaluateConfig ReadEvaluateConfig(JsonReader r) {
  EvaluateConfig c;
  const std::string source = r.FileOrInline(
      "run", "run config", [&](const std::string& f) { c.run = run::LoadRunConfig(ResolveDataPath(f)); },
      [&](JsonReader inline_config) { c.run = run::ReadRunConfig(inline_config); });
  if (source.empty()) {
    c.run = run::LoadRunConfig(ResolveDataPath(c.run_source));
  } else {
    c.run_source = source;
  }
  if (const nlohmann::json* t = r.Raw("tasks", Need::kOptional)) {
    if (!t->is_array() || t->empty())
      r.Fail("tasks", "expected a non-empty array of tasks, got " + Excerpt(*t));
    c.tasks.clear();
    for (const auto& e : *t) {
      if (!e.is_string() || (e != "A" && e != "B" && e != "C"))
        r.Fail("tasks", "expected tasks among A, B, C, got " + Excerpt(e));
      if (std::find(c.tasks.begin(), c.tasks.end(), e.get<std::string>()) != c.tasks.end())
        r.Fail("tasks", "task " + e.get<std::string>() + " appears twice");
      c.tasks.push_back(e.get<std::string>());
    }
  }
  ReadTimes(r, "completion_times_s", c.completion_times_s, false);
  ReadTimes(r, "extrapolation_times_s", c.extrapolation_times_s, true);
  for (double t : c.extrapolation_times_s)
    if (std::find(c.completion_times_s.begin(), c.completion_times_s.end(), t) != c.completion_times_s.end())
      r.Fail("extrapolation_times_s", "command " + TimeLabel(t) + " s is in completion_times_s too");
  FieldReader fields(r);
  DescribeEvaluateConfig(fields, c);
  r.Finish();
  return c;
}

EvaluateConfig LoadEvaluateConfig(const std::string& file) {
  const nlohmann::json j = JsonReader::ParseFile(file);
  return ReadEvaluateConfig(JsonReader(j, file));
}

nlohmann::json EvaluateConfigToJson(const EvaluateConfig& c) {
  nlohmann::json j{
      {"run", c.run_source == "inline" ? run::RunConfigToJson(c.run) : nlohmann::json(c.run_source)},
      {"tasks", c.tasks},
      {"completion_times_s", c.completion_times_s},
      {"extrapolation_times_s", c.extrapolation_times_s}};
  FieldWriter fields(j);
  EvaluateConfig copy = c;
  DescribeEvaluateConfig(fields, copy);
  return j;
}

std::vector<TrialSpec> ExpandTrials(const EvaluateConfig& c, size_t models) {
  std::vector<TrialSpec> out;
  for (size_t m = 0; m < models; ++m)
    for (const std::string& task : c.tasks)
      for (double t : AllTimes(c))
        for (int k = 0; k < c.trials; ++k) out.push_back({out.size(), m, task, t, k});
  return out;
}

run::Perturbation TrialPerturbation(const EvaluateConfig& c, const std::string& task, double commanded_time_s,
                                    int trial) {
  return run::DrawPerturbation(
      c.perturbation, static_cast<uint64_t>(record::DemoSeed(c.seed, task, commanded_time_s, trial)));
}

const char* KindName(CommandKind kind) {
  switch (kind) {
    case CommandKind::kTrained:
      return "trained";
    case CommandKind::kExtrapolated:
      return "extrapolated";
    case CommandKind::kUntrained:
      break;
  }
  return "untrained";
}

CommandKind KindOf(const EvaluateConfig& c, const model::ModelArtifact& m, const std::string& task,
                   double commanded_time_s) {
  const double t = commanded_time_s;
  if (std::find(c.extrapolation_times_s.begin(), c.extrapolation_times_s.end(), t) !=
      c.extrapolation_times_s.end())
    return CommandKind::kExtrapolated;
  const auto it = m.trained_times.find(task);
  if (it != m.trained_times.end() && std::find(it->second.begin(), it->second.end(), t) != it->second.end())
    return CommandKind::kTrained;
  return CommandKind::kUntrained;
}

namespace {
nlohmann::json Optional(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }
}  // namespace

nlohmann::json TrialToJson(const Trial& t) {
  return {
      {"index", t.index},
      {"model", t.model},
      {"variant", t.variant},
      {"task", t.task},
      {"commanded_time_s", t.commanded_time_s},
      {"trial", t.trial},
      {"kind", KindName(t.kind)},
      {"success", t.success},
      {"reason", judge::ReasonName(t.reason)},
      {"detail", t.detail},
      {"completion_time_s", Optional(t.completion_time_s)},
      {"relative_error", Optional(t.relative_error)},
      {"model_command_s", Optional(t.model_command_s)},
      {"simulated_s", t.simulated_s},
      {"diagnostics",
       {{"rest_pen_down_s", t.rest_pen_down_s},
        {"peak_force_N", t.peak_force_N},
        {"progress_at_command", t.progress_at_command},
        {"progress_end", t.progress_end}}},
      {"safe_hold", t.safe_hold ? nlohmann::json{{"reason", t.safe_hold->reason}, {"at_s", t.safe_hold->at_s}}
                                : nlohmann::json()},
      {"perturbation",
       {{"start_offset_rad", t.start_offset_rad},
        {"friction_scale", t.friction_scale},
        {"encoder_noise_rad", t.encoder_noise_rad}}}};
}

// Long but linear: the trial's keys one after another, each checked where it is read, so that an error
// names the key it is in.
Trial ReadTrial(const nlohmann::json& j, const std::string& file, const std::string& where) {
  if (!j.is_object() || !j.contains("index") || !j["index"].is_number_unsigned())
    throw DataError(file, where, "expected a trial with its index, got " + Excerpt(j));
  auto bad = [&](const nlohmann::json& v, const std::string& path, const char* expected) {
    throw DataError(file, where + path, std::string("expected ") + expected + ", got " + Excerpt(v));
  };
  // The value at `path` (keys below the trial, "/diagnostics/peak_force_N"): null when an optional one is
  // absent; a required one absent is "missing".
  auto at = [&](const std::string& path, bool required) -> const nlohmann::json* {
    const nlohmann::json::json_pointer pointer(path);
    if (!j.contains(pointer)) {
      if (required) throw DataError(file, where + path, "missing");
      return nullptr;
    }
    return &j.at(pointer);
  };
  auto text = [&](const std::string& path, bool required, std::string& out) {
    if (const nlohmann::json* v = at(path, required)) {
      if (!v->is_string()) bad(*v, path, "a string");
      out = v->get<std::string>();
    }
  };
  auto number = [&](const std::string& path, bool required, double& out) {
    if (const nlohmann::json* v = at(path, required)) {
      if (!v->is_number()) bad(*v, path, "a number");
      out = v->get<double>();
    }
  };
  auto number_or_null = [&](const std::string& path, bool required, std::optional<double>& out) {
    if (const nlohmann::json* v = at(path, required)) {
      if (!v->is_number() && !v->is_null()) bad(*v, path, "a number or null");
      if (v->is_number()) out = v->get<double>();
    }
  };
  Trial t;
  t.index = j["index"].get<size_t>();
  text("/model", true, t.model);
  text("/task", true, t.task);
  std::string kind;
  text("/kind", true, kind);
  bool known = false;
  for (const CommandKind k : {CommandKind::kTrained, CommandKind::kUntrained, CommandKind::kExtrapolated})
    if (kind == KindName(k)) {
      t.kind = k;
      known = true;
    }
  if (!known) bad(j["kind"], "/kind", "trained, untrained or extrapolated");
  number("/commanded_time_s", true, t.commanded_time_s);
  if (const nlohmann::json* v = at("/success", true)) {
    if (!v->is_boolean()) bad(*v, "/success", "true or false");
    t.success = v->get<bool>();
  }
  number_or_null("/relative_error", true, t.relative_error);
  text("/variant", false, t.variant);
  if (const nlohmann::json* v = at("/trial", false)) {
    if (!v->is_number_integer()) bad(*v, "/trial", "an integer");
    t.trial = v->get<int>();
  }
  std::string reason = judge::ReasonName(t.reason);
  text("/reason", false, reason);
  if (const auto parsed = judge::ParseReason(reason)) {
    t.reason = *parsed;
  } else {
    bad(j["reason"], "/reason",
        "one of the judge's reasons (ok, unfinished, not recognisable, wrong letter, wrong "
        "order, stall)");
  }
  text("/detail", false, t.detail);
  number_or_null("/completion_time_s", false, t.completion_time_s);
  number_or_null("/model_command_s", false, t.model_command_s);
  number("/simulated_s", false, t.simulated_s);
  number("/diagnostics/rest_pen_down_s", false, t.rest_pen_down_s);
  number("/diagnostics/peak_force_N", false, t.peak_force_N);
  number("/diagnostics/progress_at_command", false, t.progress_at_command);
  number("/diagnostics/progress_end", false, t.progress_end);
  if (const nlohmann::json* v = at("/safe_hold", false); v && !v->is_null()) {
    Trial::Hold hold;
    text("/safe_hold/reason", true, hold.reason);
    number("/safe_hold/at_s", true, hold.at_s);
    t.safe_hold = hold;
  }
  for (size_t k = 0; k < 3; ++k)
    number("/perturbation/start_offset_rad/" + std::to_string(k), false, t.start_offset_rad[k]);
  number("/perturbation/friction_scale", false, t.friction_scale);
  number("/perturbation/encoder_noise_rad", false, t.encoder_noise_rad);
  return t;
}

ModelEntry BaselineEntry(const std::string& file) {
  ModelEntry e;
  e.label = "baseline";
  e.file = file;
  e.baseline = std::make_shared<const data::Recording>(data::ReadRecording(file));
  for (const auto& d : e.baseline->demos) {
    auto& times = e.artifact.trained_times[d.task];
    if (std::find(times.begin(), times.end(), d.commanded_time_s) == times.end())
      times.push_back(d.commanded_time_s);
  }
  for (auto& [task, times] : e.artifact.trained_times) std::sort(times.begin(), times.end());
  return e;
}

namespace {

// One trial: its rollout, its result and, if kept, its rollout file.
Trial RunTrial(const EvaluateConfig& c, const std::vector<ModelEntry>& models, const TrialSpec& t,
               const std::string& out_dir) {
  const ModelEntry& m = models[t.model];
  run::RolloutOptions o;
  o.perturbation = TrialPerturbation(c, t.task, t.commanded_time_s, t.trial);
  run::RolloutResult r =
      m.baseline ? run::RolloutBaseline(*m.baseline, m.file, c.run, t.task, t.commanded_time_s, t.trial, o)
                 : run::Rollout(m.artifact, m.file, c.run, t.task, t.commanded_time_s, o);
  if (r.EndedEarly())
    throw device::DeviceLost(r.ended_early.detail);  // the grid stops; its saved trials stay
  Trial trial;
  trial.index = t.index;
  trial.model = m.label;
  trial.variant = m.baseline ? std::string("baseline") : model::VariantName(m.artifact.spec.variant);
  trial.task = t.task;
  trial.commanded_time_s = t.commanded_time_s;
  trial.trial = t.trial;
  trial.kind = KindOf(c, m.artifact, t.task, t.commanded_time_s);
  trial.success = r.verdict.success;
  trial.reason = r.verdict.reason;
  trial.detail = r.verdict.detail;
  if (std::isfinite(r.verdict.completion_time_s)) {
    trial.completion_time_s = r.verdict.completion_time_s;
    trial.relative_error = (r.verdict.completion_time_s - t.commanded_time_s) / t.commanded_time_s;
  }
  if (r.model_command_s > 0.0) trial.model_command_s = r.model_command_s;
  trial.simulated_s = r.duration_s;
  trial.rest_pen_down_s = r.verdict.rest_pen_down_s;
  trial.peak_force_N = r.verdict.peak_force_N;
  trial.progress_at_command = r.verdict.progress_at_command;
  trial.progress_end = r.verdict.progress_end;
  if (r.held) trial.safe_hold = Trial::Hold{r.hold_reason, r.hold_at_s};
  trial.start_offset_rad = o.perturbation.start_offset_rad;
  trial.friction_scale = o.perturbation.friction_scale;
  trial.encoder_noise_rad = o.perturbation.encoder_noise_rad;
  if (c.keep_rollouts && t.trial == 0) {
    const std::string dir = RolloutsDir(out_dir, m.label);
    CreateDirectories(dir);
    data::Recording rec;
    rec.rate_hz = c.run.record.sim.rates.control_hz;
    rec.source = "rollout";
    rec.config_json = nlohmann::json{{"tool", "tempo-evaluate"}, {"trial", TrialToJson(trial)}}.dump();
    rec.inputs = {m.file + " " + m.sha256};
    rec.demos.push_back(std::move(r.log));
    data::WriteRecording(dir + "/" + t.task + "_" + TimeLabel(t.commanded_time_s) + "s.h5", rec);
  }
  return trial;
}

}  // namespace

std::vector<Trial> RunTrials(const EvaluateConfig& c, const std::vector<ModelEntry>& models, int shard,
                             int shards, const std::string& out_dir, const std::vector<Trial>& finished,
                             const std::function<void(size_t, size_t, const std::vector<Trial>&)>& on_done,
                             int jobs) {
  std::vector<TrialSpec> mine;
  for (const TrialSpec& t : ExpandTrials(c, models.size()))
    if (static_cast<int>(t.index % static_cast<size_t>(shards)) == shard) mine.push_back(t);
  std::map<size_t, const Trial*> done;
  for (const Trial& t : finished) done[t.index] = &t;

  // Slot i holds trial mine[i] once it is known (finished before, or run now).
  std::vector<std::optional<Trial>> slots(mine.size());
  std::vector<size_t> todo;
  for (size_t i = 0; i < mine.size(); ++i) {
    if (const auto it = done.find(mine[i].index); it != done.end())
      slots[i] = *it->second;
    else
      todo.push_back(i);
  }
  size_t known = mine.size() - todo.size();
  auto so_far = [&] {
    std::vector<Trial> trials;
    for (const auto& t : slots)
      if (t) trials.push_back(*t);
    return trials;
  };

  std::mutex mutex;  // slots, known, on_done, first_error
  std::atomic<size_t> next{0};
  std::exception_ptr first_error;
  // Under the lock: keep the first error (of a trial or of on_done, e.g. a partial save that cannot be
  // written) for the caller's thread, and let the others stop after their trial.
  auto fail = [&] {
    if (!first_error) first_error = std::current_exception();
    next = todo.size();
  };
  auto worker = [&] {
    for (size_t k = next++; k < todo.size(); k = next++) {
      Trial trial;
      try {
        trial = RunTrial(c, models, mine[todo[k]], out_dir);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        fail();
        return;
      }
      const std::lock_guard<std::mutex> lock(mutex);
      slots[todo[k]] = std::move(trial);
      ++known;
      if (!on_done || first_error) continue;
      try {
        on_done(known, mine.size(), so_far());
      } catch (...) {
        fail();
        return;
      }
    }
  };
  const unsigned hardware = std::max(1U, std::thread::hardware_concurrency());
  const size_t threads =
      std::min<size_t>(todo.size(), jobs > 0 ? static_cast<size_t>(jobs) : static_cast<size_t>(hardware));
  std::vector<std::thread> pool;
  for (size_t i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (first_error) std::rethrow_exception(first_error);
  return so_far();
}

std::pair<double, double> Wilson95(int successes, int trials) {
  if (trials <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054, n = trials, p = successes / n;
  const double centre = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double half = z / (1 + z * z / n) * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n));
  // At 0 or n successes the bound is 0 or 1 exactly (the formula's rounding leaves 1e-15).
  return {successes <= 0 ? 0.0 : std::max(0.0, centre - half),
          successes >= trials ? 1.0 : std::min(1.0, centre + half)};
}

namespace {

nlohmann::json WilsonJson(int successes, int trials) {
  const auto [low, high] = Wilson95(successes, trials);
  return nlohmann::json::array({low, high});
}

// "33.3% [25.9-41.7]": the rate and its Wilson 95 % interval, in percent, three significant digits.
std::string RateWithInterval(int successes, int trials) {
  const auto [low, high] = Wilson95(successes, trials);
  std::ostringstream s;
  s.precision(3);
  s << (trials ? 100.0 * successes / trials : 0.0) << "% [" << 100.0 * low << "-" << 100.0 * high << "]";
  return s.str();
}

}  // namespace

namespace {

// The trials in the grid's order, each checked to be the trial its index names, none missing or twice.
std::vector<const Trial*> TrialsInGridOrder(const EvaluateConfig& c, const nlohmann::json& models,
                                            const std::vector<Trial>& trials, const std::string& where) {
  const std::vector<TrialSpec> grid = ExpandTrials(c, models.size());
  const size_t expected = grid.size();
  std::vector<const Trial*> by_index(expected, nullptr);
  for (const Trial& t : trials) {
    const size_t i = t.index;
    if (i >= expected)
      throw DataError(
          where, "/trials",
          "trial index " + std::to_string(i) + " outside the grid of " + std::to_string(expected));
    if (by_index[i]) throw DataError(where, "/trials", "trial " + std::to_string(i) + " appears twice");
    // A trial is counted in the cell its fields name: they must be those of its index.
    const TrialSpec& s = grid[i];
    const nlohmann::json& label = models[s.model].at("label");
    if (t.model != label || t.task != s.task || t.commanded_time_s != s.commanded_time_s) {
      std::ostringstream what;
      what << "trial " << i << " is " << nlohmann::json(t.model).dump() << ", task "
           << nlohmann::json(t.task).dump() << " at " << nlohmann::json(t.commanded_time_s).dump()
           << " s, where the grid has " << label.dump() << ", task \"" << s.task << "\" at "
           << s.commanded_time_s << " s";
      throw DataError(where, "/trials", what.str());
    }
    by_index[i] = &t;
  }
  for (size_t i = 0; i < expected; ++i)
    if (!by_index[i])
      throw DataError(where, "/trials",
                      "trial " + std::to_string(i) + " of " + std::to_string(expected) + " is missing");
  return by_index;
}

// The mean and the worst of the absolute relative errors; nulls without any.
std::pair<nlohmann::json, nlohmann::json> ErrorStats(const std::vector<double>& e) {
  double sum = 0.0, worst = 0.0;
  for (double x : e) {
    sum += std::abs(x);
    worst = std::max(worst, std::abs(x));
  }
  if (e.empty()) return {nlohmann::json(), nlohmann::json()};
  return {nlohmann::json(sum / static_cast<double>(e.size())), nlohmann::json(worst)};
}

using ErrorsByTaskAndKind = std::map<std::pair<std::string, std::string>, std::vector<double>>;

// Completion time against command per task and kind, over the timed trials and the successful ones.
nlohmann::json CompletionTable(const ErrorsByTaskAndKind& errors, const ErrorsByTaskAndKind& ok_errors) {
  nlohmann::json completion = nlohmann::json::array();
  for (const auto& [key, e] : errors) {
    const auto [mean, worst] = ErrorStats(e);
    const auto found = ok_errors.find(key);
    const std::vector<double> ok = found == ok_errors.end() ? std::vector<double>{} : found->second;
    const auto [ok_mean, ok_worst] = ErrorStats(ok);
    completion.push_back({{"task", key.first},
                          {"kind", key.second},
                          {"trials_timed", e.size()},
                          {"mean_abs_relative_error", mean},
                          {"worst_relative_error", worst},
                          {"successful_trials", ok.size()},
                          {"successful_mean_abs_relative_error", ok_mean},
                          {"successful_worst_relative_error", ok_worst}});
  }
  return completion;
}

// One model's row: its cells (task x command), the grid's and the extrapolation's successes with their
// Wilson intervals, by kind, and the completion-time table.
nlohmann::json ModelAggregate(const EvaluateConfig& c, const nlohmann::json& m,
                              const std::vector<const Trial*>& by_index) {
  const std::string label = m.at("label");
  nlohmann::json cells = nlohmann::json::array();
  int grid_ok = 0, grid_n = 0, extra_ok = 0, extra_n = 0;
  std::map<std::string, std::pair<int, int>> by_kind;
  ErrorsByTaskAndKind errors, ok_errors;  // (task, kind) -> relative errors
  for (const std::string& task : c.tasks)
    for (double t : AllTimes(c)) {
      int ok = 0, n = 0;
      std::string kind;
      bool extrapolated = false;
      for (const Trial* trial : by_index) {
        if (trial->model != label || trial->task != task || trial->commanded_time_s != t) continue;
        ++n;
        ok += trial->success;
        kind = KindName(trial->kind);
        extrapolated = trial->kind == CommandKind::kExtrapolated;
        if (trial->relative_error) {
          errors[{task, kind}].push_back(*trial->relative_error);
          if (trial->success) ok_errors[{task, kind}].push_back(*trial->relative_error);
        }
      }
      cells.push_back(
          {{"task", task}, {"commanded_time_s", t}, {"kind", kind}, {"successes", ok}, {"trials", n}});
      by_kind[kind].first += ok;
      by_kind[kind].second += n;
      (extrapolated ? extra_ok : grid_ok) += ok;
      (extrapolated ? extra_n : grid_n) += n;
    }
  nlohmann::json kinds;
  for (const auto& [kind, v] : by_kind)
    kinds[kind] = {{"successes", v.first}, {"trials", v.second}, {"wilson95", WilsonJson(v.first, v.second)}};
  return {{"label", label},
          {"file", m.at("file")},
          {"variant", m.at("variant")},
          {"grid_successes", grid_ok},
          {"grid_trials", grid_n},
          {"grid_success_rate", grid_n ? static_cast<double>(grid_ok) / grid_n : 0.0},
          {"grid_success_wilson95", WilsonJson(grid_ok, grid_n)},
          {"extrapolation_successes", extra_ok},
          {"extrapolation_trials", extra_n},
          {"extrapolation_success_wilson95", WilsonJson(extra_ok, extra_n)},
          {"by_kind", kinds},
          {"cells", cells},
          {"completion_time", CompletionTable(errors, ok_errors)}};
}

}  // namespace

nlohmann::json Aggregate(const EvaluateConfig& c, const nlohmann::json& models,
                         const std::vector<Trial>& trials, const std::string& where) {
  const std::vector<const Trial*> by_index = TrialsInGridOrder(c, models, trials, where);
  nlohmann::json out{{"config", EvaluateConfigToJson(c)}, {"models", nlohmann::json::array()}};
  for (const auto& m : models) out["models"].push_back(ModelAggregate(c, m, by_index));
  return out;
}

namespace {

std::string Table(const nlohmann::json& a, bool markdown) {
  std::ostringstream s;
  const auto& models = a.at("models");
  if (models.empty()) return "";
  std::vector<std::pair<double, std::string>> columns;
  for (const auto& cell : models[0].at("cells")) {
    const std::pair<double, std::string> col{cell.at("commanded_time_s").get<double>(),
                                             cell.at("kind") == "extrapolated" ? "x" : ""};
    if (std::find(columns.begin(), columns.end(), col) == columns.end()) columns.push_back(col);
  }
  const std::string sep = markdown ? " | " : ",";
  s << (markdown ? "| model | task" : "model,task");
  for (const auto& [t, x] : columns) s << sep << TimeLabel(t) << " s" << (x.empty() ? "" : " (extrapolated)");
  s << sep << (markdown ? "success [Wilson 95 %] |\n" : "success,success_low,success_high\n");
  if (markdown) {
    s << "|---|---";
    for (size_t i = 0; i <= columns.size(); ++i) s << "|---";
    s << "|\n";
  }
  for (const auto& m : models) {
    std::map<std::string, std::pair<int, int>> per_task;
    std::vector<std::string> tasks;
    for (const auto& cell : m.at("cells")) {
      const std::string task = cell.at("task");
      if (std::find(tasks.begin(), tasks.end(), task) == tasks.end()) tasks.push_back(task);
      if (cell.at("kind") != "extrapolated") {
        per_task[task].first += cell.at("successes").get<int>();
        per_task[task].second += cell.at("trials").get<int>();
      }
    }
    for (const std::string& task : tasks) {
      s << (markdown ? "| " : "") << m.at("label").get<std::string>() << sep << task;
      for (const auto& cell : m.at("cells")) {
        if (cell.at("task") != task) continue;
        const std::string v = std::to_string(cell.at("successes").get<int>()) + "/" +
                              std::to_string(cell.at("trials").get<int>());
        const bool trained = cell.at("kind") == "trained";
        s << sep << (trained ? (markdown ? "**" + v + "**" : v + "*") : v);
      }
      const auto [ok, n] = per_task[task];
      if (markdown) {
        s << sep << RateWithInterval(ok, n) << " |\n";
      } else {
        const auto [low, high] = Wilson95(ok, n);
        std::ostringstream pct;
        pct.precision(3);
        pct << (n ? 100.0 * ok / n : 0.0) << "%," << 100.0 * low << "%," << 100.0 * high << "%";
        s << sep << pct.str() << "\n";
      }
    }
  }
  return s.str();
}

}  // namespace

std::string TableMarkdown(const nlohmann::json& a) {
  std::ostringstream s;
  s << Table(a, true)
    << "\nCells: successes/trials; **bold**: a command the model was trained on; success: over the "
       "grid without extrapolation, with its Wilson 95 % interval (two rates differ only where their "
       "intervals do not overlap).\n\n"
       "| model | success over the grid [Wilson 95 %] | extrapolation [Wilson 95 %] |\n|---|---|---|\n";
  for (const auto& m : a.at("models")) {
    const int ok = m.at("grid_successes"), n = m.at("grid_trials");
    const int x_ok = m.at("extrapolation_successes"), x_n = m.at("extrapolation_trials");
    s << "| " << m.at("label").get<std::string>() << " | " << ok << "/" << n << " ("
      << RateWithInterval(ok, n) << ") | " << x_ok << "/" << x_n << " (" << RateWithInterval(x_ok, x_n)
      << ") |\n";
  }
  return s.str();
}

std::string TableCsv(const nlohmann::json& a) { return Table(a, false); }

std::string CompletionMarkdown(const nlohmann::json& a) {
  std::ostringstream s;
  s.precision(3);
  auto pct = [](const nlohmann::json& v) {
    if (v.is_null()) return std::string("-");
    std::ostringstream p;
    p.precision(3);
    p << 100.0 * v.get<double>() << "%";
    return p.str();
  };
  s << "| model | task | commands | successful trials | mean abs. relative error | worst | timed trials | "
       "mean abs. "
       "relative error | worst |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : a.at("models"))
    for (const auto& e : m.at("completion_time"))
      s << "| " << m.at("label").get<std::string>() << " | " << e.at("task").get<std::string>() << " | "
        << e.at("kind").get<std::string>() << " | " << e.at("successful_trials").get<size_t>() << " | "
        << pct(e.at("successful_mean_abs_relative_error")) << " | "
        << pct(e.at("successful_worst_relative_error")) << " | " << e.at("trials_timed").get<size_t>()
        << " | " << pct(e.at("mean_abs_relative_error")) << " | " << pct(e.at("worst_relative_error"))
        << " |\n";
  s << "\nRelative error of the measured completion time (motion onset to the end of the last stroke) "
       "against the "
       "command: over the successful trials, and over every trial with at least one stroke, successful or "
       "not.\n";
  return s.str();
}

}  // namespace tempo::eval
