#include "eval/grid_io.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/sha256.h"
#include "core/version.h"

namespace tempo::eval {

namespace {

// The output folder's files (the layout in grid_io.h), each named once.
constexpr const char* kTrials = "trials.json";
constexpr const char* kSummary = "summary.json";
constexpr const char* kTableMd = "table.md";
constexpr const char* kTableCsv = "table.csv";
constexpr const char* kCompletion = "completion.md";
constexpr const char* kRollouts = "rollouts";

std::string In(const std::string& dir, const char* name) { return dir + "/" + name; }

}  // namespace

namespace {

namespace fs = std::filesystem;

// What the trials depend on beyond the config as written: the run, record and sim configs it names, as
// their values, and the sha256 of the robot and letter files they name. A resumed or merged grid must have
// the same, so that editing a named file between the parts cannot mix two simulators or two judges.
nlohmann::json GridInputs(const EvaluateConfig& c) {
  EvaluateConfig resolved = c;
  resolved.run_source = "inline";
  resolved.run.record_source = "inline";
  nlohmann::json files = nlohmann::json::object();
  for (const std::string& named : run::NamedFiles(c.run, c.tasks))
    files[named] = Sha256OfFile(ResolveDataPath(named));
  return {{"config", EvaluateConfigToJson(resolved)}, {"files", files}};
}

// Aggregates first (a grid with missing trials is refused before anything is written), then writes.
nlohmann::json WriteResults(const std::string& dir, const EvaluateConfig& config,
                            const nlohmann::json& inputs, const nlohmann::json& models,
                            const std::vector<Trial>& trials, const std::string& shard,
                            const std::string& where, const std::function<void()>& before_writing = nullptr) {
  const bool complete = shard == "complete";
  const nlohmann::json aggregate = complete ? Aggregate(config, models, trials, where) : nlohmann::json();
  CreateDirectories(dir);
  if (before_writing) before_writing();
  nlohmann::json trials_json = nlohmann::json::array();
  for (const Trial& t : trials) trials_json.push_back(TrialToJson(t));
  WriteTextFileAtomically(In(dir, kTrials), nlohmann::json{{"tool", ToolVersion()},
                                                           {"config", EvaluateConfigToJson(config)},
                                                           {"inputs", inputs},
                                                           {"models", models},
                                                           {"shard", shard},
                                                           {"trials", trials_json}}
                                                    .dump(1) +
                                                "\n");
  if (!complete) return aggregate;
  WriteTextFileAtomically(In(dir, kSummary), aggregate.dump(2) + "\n");
  WriteTextFileAtomically(In(dir, kTableMd), TableMarkdown(aggregate));
  WriteTextFileAtomically(In(dir, kTableCsv), TableCsv(aggregate));
  WriteTextFileAtomically(In(dir, kCompletion), CompletionMarkdown(aggregate));
  return aggregate;
}

std::string StringAt(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? *it->get_ptr<const std::string*>() : std::string();
}

// Parts made on different machines name the same model by different paths: compare what the models are.
nlohmann::json Identity(const nlohmann::json& models) {
  nlohmann::json id = nlohmann::json::array();
  for (const auto& m : models) id.push_back({m.at("label"), m.at("variant"), m.at("sha256")});
  return id;
}

// The trials.json of a run to resume or of a shard to merge. It is tempo-evaluate's data, not a config: its
// faults are bad data (exit code 4). A trial without its index or without a field the summary reads is
// refused here (ReadTrial), before it is looked up; `trials` gets them.
nlohmann::json ReadTrialsFile(const std::string& file, std::vector<Trial>& trials_out) {
  nlohmann::json j;
  try {
    j = JsonReader::ParseFile(file);
  } catch (const InputError& e) {
    throw Error(ExitCode::kBadData, e.what());
  }
  if (!j.contains("config") || !j.contains("models") || !j.contains("trials"))
    throw DataError(file, "/", "not the trials.json of tempo-evaluate");
  const nlohmann::json& models = j["models"];
  if (!models.is_array())
    throw DataError(file, "/models", "expected an array of models, got " + Excerpt(models));
  for (size_t i = 0; i < models.size(); ++i)
    for (const char* key : {"label", "variant", "sha256"})
      if (!models[i].is_object() || !models[i].contains(key) || !models[i][key].is_string())
        throw DataError(
            file, "/models/" + std::to_string(i) + "/" + key,
            "expected a string, got " +
                Excerpt(models[i].is_object() && models[i].contains(key) ? models[i][key] : models[i]));
  const nlohmann::json& trials = j["trials"];
  if (!trials.is_array())
    throw DataError(file, "/trials", "expected an array of trials, got " + Excerpt(trials));
  for (size_t i = 0; i < trials.size(); ++i)
    trials_out.push_back(ReadTrial(trials[i], file, "/trials/" + std::to_string(i)));
  return j;
}

}  // namespace

std::string RolloutsDir(const std::string& out_dir, const std::string& model_label) {
  return In(out_dir, kRollouts) + "/" + model_label;
}

std::vector<std::string> OutputNames() {
  return {kTrials, kSummary, kTableMd, kTableCsv, kCompletion, std::string(kRollouts) + "/"};
}

std::vector<ModelEntry> LoadModels(const std::vector<std::string>& files, const std::string& baseline_file,
                                   nlohmann::json& models_json) {
  std::vector<ModelEntry> models;
  models_json = nlohmann::json::array();
  auto record = [&](ModelEntry e, const std::string& variant) {
    nlohmann::json entry{{"label", e.label},
                         {"file", e.file},
                         {"variant", variant},
                         {"sha256", e.sha256},
                         {"trained_times", e.artifact.trained_times}};
    // An ensemble's manifest names its members; their digests record what ran.
    for (const std::string& member : e.artifact.member_files)
      entry["members"].push_back({{"file", member}, {"sha256", Sha256OfFile(member)}});
    models_json.push_back(std::move(entry));
    models.push_back(std::move(e));
  };
  for (const std::string& f : files) {
    ModelEntry e;
    e.file = f;
    e.artifact = model::ReadModel(f);
    e.sha256 = Sha256OfFile(f);
    const std::string variant = model::VariantName(e.artifact.spec.variant);
    int same = 0;
    for (const auto& m : models) same += m.label.rfind(variant, 0) == 0;
    e.label = same > 0 ? variant + "#" + std::to_string(same + 1) : variant;
    record(std::move(e), variant);
  }
  if (!baseline_file.empty()) {
    ModelEntry e = BaselineEntry(baseline_file);
    e.sha256 = Sha256OfFile(baseline_file);
    record(std::move(e), "baseline");
  }
  return models;
}

nlohmann::json EvaluateGrid(const EvaluateConfig& config, const std::vector<ModelEntry>& models,
                            const nlohmann::json& models_json, const GridRun& run) {
  const int shard = run.shard, shards = run.shards;
  const std::string& out = run.out_dir;
  const std::string shard_label =
      shards == 1 ? "complete" : std::to_string(shard) + "/" + std::to_string(shards);
  std::vector<Trial> finished;
  const std::string previous = In(out, kTrials);
  const nlohmann::json inputs = GridInputs(config);
  if (fs::exists(previous)) {
    const nlohmann::json j = ReadTrialsFile(previous, finished);
    const std::string shard_of = StringAt(j, "shard");
    if (j.value("config", nlohmann::json()) != EvaluateConfigToJson(config) ||
        j.value("models", nlohmann::json()) != models_json ||
        (shard_of != shard_label && shard_of != shard_label + " (partial)"))
      throw DataError(previous, "/config",
                      "--out holds the trials of another grid, other models or another shard; choose another "
                      "--out or remove it");
    if (j.value("inputs", nlohmann::json()) != inputs)
      throw DataError(previous, "/inputs",
                      "--out holds trials made with other run, record, sim, robot or letter files than the "
                      "config names now; choose another --out or remove it");
  }
  // Before the first trial: a model that cannot run in the loop or lacks one of the config's tasks (a
  // baseline without a demonstration of one), or an --out that cannot be made, fails now, not after hours of
  // trials.
  for (const ModelEntry& m : models) {
    if (!m.baseline) run::CheckModelFitsLoop(m.artifact, m.file, config.run);
    for (const std::string& task : config.tasks) {
      if (m.baseline) {
        run::BaselineDemonstration(*m.baseline, m.file, task, 1.0, 0);
      } else {
        run::CheckModelTask(m.artifact, m.file, task);
      }
    }
  }
  CreateDirectories(out);
  CheckCanCreate(In(out, kTrials));  // now, not after the grid
  const size_t total = ExpandTrials(config, models.size()).size();
  const auto mine =
      static_cast<long>((total + static_cast<size_t>(shards - 1 - shard)) / static_cast<size_t>(shards));
  Progress progress("tempo-evaluate", mine, run.quiet, static_cast<long>(finished.size()));
  auto last_save = std::chrono::steady_clock::now();
  const std::vector<Trial> trials = RunTrials(
      config, models, shard, shards, out, finished,
      [&](size_t done, size_t, const std::vector<Trial>& so_far) {
        progress.Update(static_cast<long>(done));
        if (std::chrono::steady_clock::now() - last_save > std::chrono::duration<double>(run.save_every_s)) {
          WriteResults(out, config, inputs, models_json, so_far, shard_label + " (partial)", out);
          last_save = std::chrono::steady_clock::now();
        }
      },
      run.jobs);
  progress.Finish(mine);
  return WriteResults(out, config, inputs, models_json, trials, shard_label, out);
}

nlohmann::json MergeShards(const std::vector<std::string>& parts, const std::string& out) {
  nlohmann::json first;
  std::vector<Trial> trials;
  std::map<int, std::string> shard_parts;  // K of "K/N" -> the part that holds it
  int split = 0;                           // N
  for (const std::string& part : parts) {
    const std::string file = In(part, kTrials);
    std::vector<Trial> part_trials;
    const nlohmann::json j = ReadTrialsFile(file, part_trials);
    // The parts of one split, each once and finished.
    const std::string label = StringAt(j, "shard");
    int k = -1, n = 0;
    char rest = 0;
    if (label.find("(partial)") != std::string::npos)
      throw DataError(file, "/shard",
                      "holds the unfinished shard '" + label +
                          "' (its run stopped before its last trial); rerun "
                          "tempo-evaluate with the same --shard into " +
                          part + " to finish it");
    if (label == "complete") {  // a run of the whole grid (--shard 0/1): the one part of a 1-way split
      k = 0;
      n = 1;
    } else if (std::sscanf(label.c_str(), "%d/%d%c", &k, &n, &rest) != 2 || k < 0 || n < 1 || k >= n) {
      throw DataError(file, "/shard",
                      "expected a shard 'K/N' of tempo-evaluate --shard, got '" + label + "'");
    }
    if (split != 0 && n != split)
      throw DataError(file, "/shard",
                      "shard " + label + " of a " + std::to_string(n) + "-way split, but " + parts.front() +
                          " is of a " + std::to_string(split) + "-way split");
    split = n;
    if (const auto it = shard_parts.find(k); it != shard_parts.end())
      throw DataError(file, "/shard", "shard " + label + " again (" + it->second + " holds it too)");
    shard_parts[k] = part;
    if (first.is_null()) {
      first = j;
    } else if (j["config"] != first["config"]) {
      throw DataError(file, "/config", "another grid than " + parts.front() + "'s");
    } else if (Identity(j["models"]) != Identity(first["models"])) {
      throw DataError(file, "/models", "other models than " + parts.front() + "'s");
    } else if (j.value("inputs", nlohmann::json()) != first.value("inputs", nlohmann::json())) {
      throw DataError(file, "/inputs",
                      "made with other run, record, sim, robot or letter files than " + parts.front() + "'s");
    }
    trials.insert(trials.end(), part_trials.begin(), part_trials.end());
  }
  // The config in a trials.json is data the tool wrote (exit 4 when it is broken), not the user's config.
  EvaluateConfig config;
  try {
    config = ReadEvaluateConfig(JsonReader(first["config"], parts.front() + "/trials.json", "/config"));
  } catch (const InputError& e) {
    throw Error(ExitCode::kBadData, e.what());
  }
  std::sort(trials.begin(), trials.end(), [](const Trial& a, const Trial& b) { return a.index < b.index; });
  auto copy_rollouts = [&] {
    for (const std::string& part : parts)
      if (fs::exists(In(part, kRollouts))) CopyTreeAtomically(In(part, kRollouts), In(out, kRollouts));
  };
  return WriteResults(out, config, first.value("inputs", nlohmann::json()), first["models"], trials,
                      "complete", "the parts " + parts.front() + " ...", copy_rollouts);
}

}  // namespace tempo::eval
