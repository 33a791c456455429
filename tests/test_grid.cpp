// The trial grid of tempo-evaluate (lib/eval/grid.h): its order and indices, the seeded perturbations every
// model meets alike, the kind of a command, shards that merge to the run in one piece, aggregates that refuse
// incomplete or repeated trials, and the Table II layout. The models are constant (constant_model.h): they
// hold still at a start pose and never write, so every trial fails as "unfinished".
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "constant_model.h"
#include "core/error.h"
#include "core/version.h"
#include "data/recording.h"
#include "eval/grid.h"

namespace tempo {
namespace {

namespace fs = std::filesystem;

// Two tasks, two grid commands and one extrapolation command, two trials: 12 trials per model.
eval::EvaluateConfig SmallConfig() {
  eval::EvaluateConfig c;
  c.run = run::LoadRunConfig(DataDir() + "/configs/run.json");
  c.tasks = {"A", "C"};
  c.completion_times_s = {1.0, 2.0};
  c.extrapolation_times_s = {3.0};
  c.trials = 2;
  c.keep_rollouts = false;
  return c;
}

// "hold-A" holds A's start pose and records no training commands; "hold-C" holds C's, trained on A at 1 s
// and C at 2 s.
eval::ModelEntry Entry(const std::string& label, const model::ModelArtifact& m) {
  eval::ModelEntry e;
  e.label = label;
  e.file = label + ".h5";
  e.artifact = m;
  return e;
}

std::vector<eval::ModelEntry> Models(const eval::EvaluateConfig& c) {
  eval::ModelEntry a = Entry("hold-A", ConstantModel(Hold(StartOf(c.run, "A"))));
  eval::ModelEntry b = Entry("hold-C", ConstantModel(Hold(StartOf(c.run, "C"))));
  b.artifact.trained_times = {{"A", {1.0}}, {"C", {2.0}}};
  return {a, b};
}

nlohmann::json ModelsJson(const std::vector<eval::ModelEntry>& models) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& m : models)
    j.push_back(
        {{"label", m.label}, {"file", m.file}, {"variant", model::VariantName(m.artifact.spec.variant)}});
  return j;
}

// The trials of the small grid for both models, run once for the whole suite (24 rollouts).
const std::vector<eval::Trial>& AllTrials() {
  static const std::vector<eval::Trial> trials = [] {
    const eval::EvaluateConfig c = SmallConfig();
    return eval::RunTrials(c, Models(c), 0, 1, ::testing::TempDir(), {}, {});
  }();
  return trials;
}

// Trials as trials.json holds them, for comparing whole trials.
nlohmann::json Json(const std::vector<eval::Trial>& trials) {
  nlohmann::json j = nlohmann::json::array();
  for (const eval::Trial& t : trials) j.push_back(eval::TrialToJson(t));
  return j;
}

TEST(ExpandTrials, EnumeratesModelsTasksCommandsAndTrialsWithConsecutiveIndices) {
  const eval::EvaluateConfig c = SmallConfig();
  const std::vector<eval::TrialSpec> t = eval::ExpandTrials(c, 2);
  ASSERT_EQ(t.size(), 2u * 2u * 3u * 2u);
  size_t i = 0;
  for (size_t m = 0; m < 2; ++m)
    for (const std::string task : {"A", "C"})
      for (double time : {1.0, 2.0, 3.0})  // the grid, then extrapolation
        for (int k = 0; k < 2; ++k, ++i) {
          EXPECT_EQ(t[i].index, i);
          EXPECT_EQ(t[i].model, m);
          EXPECT_EQ(t[i].task, task);
          EXPECT_EQ(t[i].commanded_time_s, time);
          EXPECT_EQ(t[i].trial, k);
        }
  EXPECT_TRUE(eval::ExpandTrials(c, 0).empty());
}

TEST(TrialPerturbation, IsTheSameForEveryModelAndRun) {
  const eval::EvaluateConfig c = SmallConfig();
  const run::Perturbation p = eval::TrialPerturbation(c, "C", 2.0, 1);
  const run::Perturbation q = eval::TrialPerturbation(c, "C", 2.0, 1);
  EXPECT_EQ(p.seed, q.seed);
  EXPECT_EQ(p.start_offset_rad, q.start_offset_rad);
  EXPECT_EQ(p.friction_scale, q.friction_scale);
  EXPECT_EQ(p.encoder_noise_rad, q.encoder_noise_rad);
  // Both models of a run met the same perturbation in every condition (the second model's trials follow the
  // first's by 12).
  const std::vector<eval::Trial>& trials = AllTrials();
  ASSERT_EQ(trials.size(), 24u);
  for (size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(trials[i].model, "hold-A");
    EXPECT_EQ(trials[i + 12].model, "hold-C");
    EXPECT_EQ(trials[i].start_offset_rad, trials[i + 12].start_offset_rad) << i;
    EXPECT_EQ(trials[i].friction_scale, trials[i + 12].friction_scale) << i;
    EXPECT_EQ(trials[i].encoder_noise_rad, trials[i + 12].encoder_noise_rad) << i;
    const run::Perturbation expected =
        eval::TrialPerturbation(c, trials[i].task, trials[i].commanded_time_s, trials[i].trial);
    EXPECT_EQ(trials[i].friction_scale, expected.friction_scale);
  }
}

TEST(TrialPerturbation, DiffersBetweenTrials) {
  const eval::EvaluateConfig c = SmallConfig();
  const run::Perturbation p0 = eval::TrialPerturbation(c, "A", 2.0, 0);
  const run::Perturbation p1 = eval::TrialPerturbation(c, "A", 2.0, 1);
  EXPECT_NE(p0.seed, p1.seed);
  EXPECT_NE(p0.start_offset_rad, p1.start_offset_rad);
  EXPECT_NE(p0.friction_scale, p1.friction_scale);
  EXPECT_NE(p0.encoder_noise_rad, p1.encoder_noise_rad);
  // ... and between conditions, and with the seed.
  EXPECT_NE(eval::TrialPerturbation(c, "C", 2.0, 0).friction_scale, p0.friction_scale);
  EXPECT_NE(eval::TrialPerturbation(c, "A", 3.0, 0).friction_scale, p0.friction_scale);
  eval::EvaluateConfig reseeded = c;
  reseeded.seed = 2;
  EXPECT_NE(eval::TrialPerturbation(reseeded, "A", 2.0, 0).friction_scale, p0.friction_scale);
}

TEST(TrialPerturbation, LiesWithinTheConfiguredRanges) {
  eval::EvaluateConfig c = SmallConfig();
  c.perturbation = {0.05, 0.3, 1e-3};
  double min_friction = 2.0, max_friction = 0.0, max_offset = 0.0;
  for (const std::string task : {"A", "B", "C"})
    for (double time : {1.0, 2.0, 5.5, 12.0})
      for (int k = 0; k < 50; ++k) {
        const run::Perturbation p = eval::TrialPerturbation(c, task, time, k);
        for (double q : p.start_offset_rad) {
          EXPECT_LE(std::abs(q), 0.05);
          max_offset = std::max(max_offset, std::abs(q));
        }
        EXPECT_GE(p.friction_scale, 1.0 - 0.3);
        EXPECT_LE(p.friction_scale, 1.0 + 0.3);
        min_friction = std::min(min_friction, p.friction_scale);
        max_friction = std::max(max_friction, p.friction_scale);
        EXPECT_GE(p.encoder_noise_rad, 0.0);
        EXPECT_LE(p.encoder_noise_rad, 1e-3);
      }
  // 600 uniform draws cover the ranges (not a constant, not one side only).
  EXPECT_LT(min_friction, 0.75);
  EXPECT_GT(max_friction, 1.25);
  EXPECT_GT(max_offset, 0.045);
  // Zero ranges: no perturbation but the noise seed.
  c.perturbation = {0.0, 0.0, 0.0};
  const run::Perturbation none = eval::TrialPerturbation(c, "A", 2.0, 0);
  EXPECT_EQ(none.start_offset_rad, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(none.friction_scale, 1.0);
  EXPECT_EQ(none.encoder_noise_rad, 0.0);
}

TEST(CommandKind, IsTrainedExtrapolatedOrUntrained) {
  const eval::EvaluateConfig c = SmallConfig();
  model::ModelArtifact m = ConstantModel(Hold(StartOf(c.run, "A")));
  m.trained_times = {{"A", {1.0}}, {"C", {2.0}}};
  EXPECT_EQ(eval::KindOf(c, m, "A", 1.0), eval::CommandKind::kTrained);
  EXPECT_EQ(eval::KindOf(c, m, "C", 2.0), eval::CommandKind::kTrained);
  EXPECT_EQ(eval::KindOf(c, m, "A", 2.0), eval::CommandKind::kUntrained);
  EXPECT_EQ(eval::KindOf(c, m, "C", 1.0), eval::CommandKind::kUntrained);
  EXPECT_EQ(eval::KindOf(c, m, "B", 1.0), eval::CommandKind::kUntrained);  // a task without training data
  EXPECT_EQ(eval::KindOf(c, m, "A", 3.0), eval::CommandKind::kExtrapolated);
  m.trained_times.clear();  // a model that records no training commands
  EXPECT_EQ(eval::KindOf(c, m, "A", 1.0), eval::CommandKind::kUntrained);
  EXPECT_STREQ(eval::KindName(eval::CommandKind::kExtrapolated), "extrapolated");
}

TEST(RunTrials, InShardsMergedEqualsOneRun) {
  const eval::EvaluateConfig c = SmallConfig();
  const std::vector<eval::ModelEntry> models = Models(c);
  std::vector<eval::Trial> merged;
  for (int shard = 0; shard < 3; ++shard) {
    const std::vector<eval::Trial> part = eval::RunTrials(c, models, shard, 3, ::testing::TempDir(), {}, {});
    EXPECT_EQ(part.size(), 8u);
    for (const eval::Trial& t : part) {
      EXPECT_EQ(t.index % 3, static_cast<size_t>(shard));
      merged.push_back(t);
    }
  }
  std::sort(merged.begin(), merged.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
  const std::vector<eval::Trial>& whole = AllTrials();
  EXPECT_EQ(Json(merged), Json(whole));
  EXPECT_EQ(eval::Aggregate(c, ModelsJson(models), merged, "shards"),
            eval::Aggregate(c, ModelsJson(models), whole, "whole"));
}

TEST(RunTrials, ReportsProgressAfterEachTrial) {
  eval::EvaluateConfig c = SmallConfig();
  c.tasks = {"A"};
  c.completion_times_s = {1.0};
  c.extrapolation_times_s = {};
  std::vector<std::pair<size_t, size_t>> calls;
  const std::vector<eval::Trial> trials = eval::RunTrials(
      c, {Models(c)[0]}, 0, 1, ::testing::TempDir(), {},
      [&](size_t done, size_t total, const std::vector<eval::Trial>&) { calls.emplace_back(done, total); });
  EXPECT_EQ(trials.size(), 2u);
  EXPECT_EQ(calls, (std::vector<std::pair<size_t, size_t>>{{1, 2}, {2, 2}}));
}

// On several threads: the same trials as on one, progress counted once per trial, and an error of the
// progress callback (a partial save that cannot be written) reaches the caller instead of ending the process.
TEST(RunTrials, OnSeveralThreadsGivesTheSameTrialsAndPassesErrorsOn) {
  const eval::EvaluateConfig c = SmallConfig();
  const auto models = Models(c);
  const std::vector<eval::Trial> one = eval::RunTrials(c, models, 0, 1, ::testing::TempDir(), {}, {}, 1);
  size_t calls = 0, last = 0;
  const std::vector<eval::Trial> three = eval::RunTrials(
      c, models, 0, 1, ::testing::TempDir(), {},
      [&](size_t done, size_t, const std::vector<eval::Trial>& so_far) {
        ++calls;
        last = std::max(last, done);
        EXPECT_EQ(so_far.size(), done);
      },
      3);
  EXPECT_EQ(Json(three), Json(one));
  EXPECT_EQ(calls, one.size());
  EXPECT_EQ(last, one.size());
  EXPECT_THROW(eval::RunTrials(
                   c, models, 0, 1, ::testing::TempDir(), {},
                   [](size_t, size_t, const std::vector<eval::Trial>&) { throw IoError("disk full"); }, 2),
               IoError);
}

TEST(Aggregate, RefusesAMissingOrRepeatedTrial) {
  const eval::EvaluateConfig c = SmallConfig();
  const nlohmann::json models = ModelsJson(Models(c));
  const std::vector<eval::Trial>& trials = AllTrials();
  EXPECT_NO_THROW(eval::Aggregate(c, models, trials, "all"));
  std::vector<eval::Trial> missing = trials;
  missing.erase(missing.begin() + 5);
  EXPECT_THROW(eval::Aggregate(c, models, missing, "missing"), DataError);
  std::vector<eval::Trial> repeated = trials;
  repeated.push_back(trials[7]);
  EXPECT_THROW(eval::Aggregate(c, models, repeated, "repeated"), DataError);
  std::vector<eval::Trial> swapped = missing;  // as many trials as the grid, one of them twice
  swapped.push_back(trials[7]);
  ASSERT_EQ(swapped.size(), trials.size());
  EXPECT_THROW(eval::Aggregate(c, models, swapped, "swapped"), DataError);
  std::vector<eval::Trial> outside = trials;
  outside.back().index = 24;
  EXPECT_THROW(eval::Aggregate(c, models, outside, "outside"), DataError);
  try {
    eval::Aggregate(c, models, missing, "the parts d0 ...");
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("the parts d0 ..."), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("trial 5 of 24 is missing"), std::string::npos) << e.what();
  }
  // A trial whose fields are not those of its index would be counted in another cell (or in none).
  std::vector<eval::Trial> moved = trials;
  moved[0].commanded_time_s = 1e308;
  try {
    eval::Aggregate(c, models, moved, "moved");
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("trial 0 is \"hold-A\", task \"A\" at 1e+308 s, where the grid has "
                                         "\"hold-A\", task \"A\" at 1 s"),
              std::string::npos)
        << e.what();
  }
}

TEST(Aggregate, CountsEveryCellAndTheKindsOfCommands) {
  const eval::EvaluateConfig c = SmallConfig();
  const nlohmann::json a = eval::Aggregate(c, ModelsJson(Models(c)), AllTrials(), "all");
  ASSERT_EQ(a["models"].size(), 2u);
  EXPECT_EQ(a["config"], eval::EvaluateConfigToJson(c));
  for (const auto& m : a["models"]) {
    EXPECT_EQ(m["cells"].size(), 6u);  // 2 tasks x 3 commands
    EXPECT_EQ(m["grid_trials"], 8);
    EXPECT_EQ(m["grid_successes"], 0);
    EXPECT_EQ(m["extrapolation_trials"], 4);
    for (const auto& cell : m["cells"]) EXPECT_EQ(cell["trials"], 2);
  }
  const auto& held_c = a["models"][1];
  EXPECT_EQ(held_c["by_kind"]["trained"]["trials"], 4);
  EXPECT_EQ(held_c["by_kind"]["untrained"]["trials"], 4);
  EXPECT_EQ(held_c["by_kind"]["extrapolated"]["trials"], 4);
  EXPECT_FALSE(a["models"][0]["by_kind"].contains("trained"));
}

TEST(TableMarkdown, MarksTrainedCellsInBoldAndCountsSuccesses) {
  const eval::EvaluateConfig c = SmallConfig();
  for (const eval::Trial& t : AllTrials()) {
    EXPECT_FALSE(t.success) << eval::TrialToJson(t).dump();
    EXPECT_EQ(t.reason, judge::Reason::kUnfinished)
        << eval::TrialToJson(t).dump();  // holding still, it never writes
  }
  const nlohmann::json a = eval::Aggregate(c, ModelsJson(Models(c)), AllTrials(), "all");
  const std::string md = eval::TableMarkdown(a);
  EXPECT_NE(md.find("| model | task | 1 s | 2 s | 3 s (extrapolated) | success [Wilson 95 %] "
                    "|\n|---|---|---|---|---|---|\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| hold-A | A | 0/2 | 0/2 | 0/2 | 0% [0-49] |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| hold-A | C | 0/2 | 0/2 | 0/2 | 0% [0-49] |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| hold-C | A | **0/2** | 0/2 | 0/2 | 0% [0-49] |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| hold-C | C | 0/2 | **0/2** | 0/2 | 0% [0-49] |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| hold-C | 0/8 (0% [0-32.4]) | 0/4 (0% [0-49]) |\n"), std::string::npos) << md;
  const std::string csv = eval::TableCsv(a);
  EXPECT_NE(csv.find("model,task,1 s,2 s,3 s (extrapolated),success,success_low,success_high\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find("hold-C,A,0/2*,0/2,0/2,0%,0%,49%\n"), std::string::npos) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);  // a header and a row per model and task
}

TEST(Wilson95, MatchesTheScoreIntervalAndItsBounds) {
  // Closed form (Wilson 1927, z = 1.96) computed independently: 45/135 -> [25.94 %, 41.65 %].
  const auto [low, high] = eval::Wilson95(45, 135);
  EXPECT_NEAR(low, 0.259397, 1e-5);
  EXPECT_NEAR(high, 0.416492, 1e-5);
  EXPECT_EQ(eval::Wilson95(0, 8).first, 0.0);
  EXPECT_NEAR(eval::Wilson95(0, 8).second, 0.324408, 1e-5);
  EXPECT_EQ(eval::Wilson95(10, 10).second, 1.0);
  EXPECT_NEAR(eval::Wilson95(10, 10).first, 0.722467, 1e-5);
  EXPECT_EQ(eval::Wilson95(0, 0), std::make_pair(0.0, 1.0));
  // The interval narrows as the trials grow at the same rate.
  const auto wide = eval::Wilson95(5, 10), narrow = eval::Wilson95(50, 100);
  EXPECT_LT(wide.first, narrow.first);
  EXPECT_GT(wide.second, narrow.second);
}

TEST(RunTrials, KeepsTheRolloutOfTheFirstTrialOfEveryCondition) {
  eval::EvaluateConfig c = SmallConfig();
  c.keep_rollouts = true;
  const std::string dir = ::testing::TempDir() + "tempo_grid_keep";
  fs::remove_all(dir);
  const std::vector<eval::ModelEntry> models = Models(c);
  const std::vector<eval::Trial> trials = eval::RunTrials(c, {models[1]}, 0, 1, dir, {}, {});
  ASSERT_EQ(trials.size(), 12u);
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir + "/rollouts/hold-C"))
    files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files,
            (std::vector<std::string>{"A_1s.h5", "A_2s.h5", "A_3s.h5", "C_1s.h5", "C_2s.h5", "C_3s.h5"}));
  const data::Recording r = data::ReadRecording(dir + "/rollouts/hold-C/C_2s.h5");
  ASSERT_EQ(r.demos.size(), 1u);
  EXPECT_EQ(r.demos[0].task, "C");
  EXPECT_EQ(r.demos[0].commanded_time_s, 2.0);
  ASSERT_FALSE(r.inputs.empty());
  EXPECT_EQ(r.inputs[0].rfind("hold-C.h5", 0), 0u) << r.inputs[0];
  const nlohmann::json made = nlohmann::json::parse(r.config_json);
  EXPECT_EQ(made["tool"], "tempo-evaluate");
  EXPECT_EQ(made["trial"]["trial"], 0);
  EXPECT_EQ(made["trial"], eval::TrialToJson(trials[8]));  // C, 2 s, trial 0
  fs::remove_all(dir);
}

TEST(RunTrials, SkipsTheTrialsAnInterruptedRunFinished) {
  const eval::EvaluateConfig c = SmallConfig();
  const std::vector<eval::Trial>& all = AllTrials();
  std::vector<eval::Trial> finished;
  for (size_t i = 0; i < all.size(); i += 2) finished.push_back(all[i]);
  finished[0].detail = "kept from the interrupted run";  // a kept trial is not run again
  size_t ran = 0;
  const std::vector<eval::Trial> resumed =
      eval::RunTrials(c, Models(c), 0, 1, ::testing::TempDir(), finished,
                      [&](size_t, size_t, const std::vector<eval::Trial>&) { ++ran; });
  ASSERT_EQ(resumed.size(), all.size());
  EXPECT_EQ(resumed[0].detail, "kept from the interrupted run");
  for (size_t i = 1; i < all.size(); ++i)
    EXPECT_EQ(eval::TrialToJson(resumed[i]), eval::TrialToJson(all[i])) << i;
  EXPECT_EQ(ran, all.size() - finished.size());
}

// A trial as trials.json holds it reads back to itself; a field the summary reads, missing or of the wrong
// kind, is bad data named at its JSON path.
TEST(Trial, ReadsBackWhatItWritesAndRefusesFieldsTheSummaryCannotRead) {
  eval::Trial t = AllTrials()[5];
  t.safe_hold = eval::Trial::Hold{"torque limit", 1.25};
  t.model_command_s = 2.5;
  const nlohmann::json j = eval::TrialToJson(t);
  EXPECT_EQ(eval::TrialToJson(eval::ReadTrial(j, "t.json", "/trials/3")), j);
  EXPECT_EQ(j["kind"], "extrapolated");  // A at 3 s, the small grid's extrapolation
  auto refused = [&](nlohmann::json bad, const std::string& expected) {
    try {
      eval::ReadTrial(bad, "t.json", "/trials/3");
      ADD_FAILURE() << "accepted " << bad.dump();
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  nlohmann::json no_success = j;
  no_success.erase("success");
  refused(no_success, "t.json: /trials/3/success: missing");
  nlohmann::json kind = j;
  kind["kind"] = "seen";
  refused(kind, "/trials/3/kind: expected trained, untrained or extrapolated, got \"seen\"");
  nlohmann::json error = j;
  error["relative_error"] = "late";
  refused(error, "/trials/3/relative_error: expected a number or null");
  nlohmann::json hold = j;
  hold["safe_hold"] = {{"reason", 3}, {"at_s", 1.0}};
  refused(hold, "/trials/3/safe_hold/reason: expected a string, got 3");
  nlohmann::json reason = j;  // the judge's reasons are an enum, read by name
  reason["reason"] = "smudged";
  refused(reason, "/trials/3/reason: expected one of the judge's reasons");
  for (const char* name : {"ok", "unfinished", "not recognisable", "wrong letter", "wrong order", "stall"}) {
    reason["reason"] = name;
    EXPECT_EQ(judge::ReasonName(eval::ReadTrial(reason, "t.json", "/trials/3").reason), std::string(name));
  }
  refused(nlohmann::json::array(), "/trials/3: expected a trial with its index");
  nlohmann::json old = j;  // a trials.json of an older tempo, without the time map's field
  old.erase("model_command_s");
  EXPECT_FALSE(eval::ReadTrial(old, "t.json", "/trials/3").model_command_s.has_value());
}

}  // namespace
}  // namespace tempo
