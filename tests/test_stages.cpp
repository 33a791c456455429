// The stages as library calls (record/stages.h, prepare/stage.h, run/stages.h, eval/stages.h), chained in
// C++ on a small grid as the tools chain them: each writes its file with what made it, returns the summary
// the tool prints, and refuses an output that is one of its inputs before reading anything.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/version.h"
#include "data/dataset.h"
#include "data/recording.h"
#include "eval/stages.h"
#include "prepare/stage.h"
#include "record/stages.h"
#include "run/stages.h"

namespace tempo {
namespace {

namespace fs = std::filesystem;

class Stages : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tempo_stages_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name)) << text;
    return Path(name);
  }
  fs::path dir_;
};

TEST_F(Stages, RecordPrepareRolloutAndGridChainAsTheToolsDo) {
  const std::string record_config =
      Write("record.json",
            R"({"grid": [{"task": "A", "completion_times_s": [3]}, {"task": "C", "completion_times_s": [2]}],
                         "repetitions": 2, "seed": 4})");
  const nlohmann::json recorded = record::RunRecordStage({record_config, Path("demos.h5"), true});
  EXPECT_EQ(recorded["demonstrations"], 4);
  ASSERT_EQ(recorded["conditions"].size(), 2u);
  EXPECT_EQ(recorded["conditions"][0]["judged_ok"], 2) << recorded.dump();
  const data::Recording demos = data::ReadRecording(Path("demos.h5"));
  EXPECT_EQ(demos.demos.size(), 4u);
  EXPECT_EQ(nlohmann::json::parse(demos.config_json)["tool"], "tempo-record");
  ASSERT_EQ(demos.inputs.size(), 1u);
  EXPECT_EQ(demos.inputs[0].rfind(record_config + " ", 0), 0u) << demos.inputs[0];

  const std::string prepare_config = Write("prepare.json", R"({"phase_offsets": 2})");
  const nlohmann::json prepared =
      prepare::RunPrepareStage({prepare_config, {Path("demos.h5")}, Path("dataset.h5")});
  EXPECT_EQ(prepared["demonstrations"], 4);
  EXPECT_GT(prepared["training_sequences"].get<int>(), 0);
  EXPECT_GT(prepared["validation_sequences"].get<int>(), 0);
  const data::Dataset dataset = data::ReadDataset(Path("dataset.h5"));
  EXPECT_EQ(dataset.inputs.size(), 2u);  // the recording and the config, hashed

  // The committed SL-TI (an ensemble with its time map) writes A in 3 s on the replica.
  const std::string model = DataDir() + "/../models/sl-ti.json";
  run::RolloutJob job{DataDir() + "/configs/run.json", model, "A", 3.0, Path("rollout.h5"), {}};
  const nlohmann::json rolled = run::RunRolloutStage(job);
  EXPECT_TRUE(rolled["success"].get<bool>()) << rolled.dump();
  EXPECT_EQ(rolled["out"], Path("rollout.h5"));
  EXPECT_GT(rolled["model_command_s"].get<double>(), 0.0);
  const data::Recording rollout = data::ReadRecording(Path("rollout.h5"));
  EXPECT_EQ(rollout.source, "rollout");
  const nlohmann::json made = nlohmann::json::parse(rollout.config_json);
  EXPECT_EQ(made["tool"], "tempo-run");
  EXPECT_EQ(made["summary"]["verdict"], rolled["verdict"]);
  // The model, the run config, the two members, the robot file and the letter: every file it read.
  EXPECT_EQ(rollout.inputs.size(), 6u);

  const std::string evaluate_config =
      Write("evaluate.json", R"({"run": "configs/run.json", "tasks": ["A"], "completion_times_s": [3],
                           "extrapolation_times_s": [], "trials": 2, "seed": 9, "keep_rollouts": false})");
  eval::GridJob grid{evaluate_config, {model}, Path("demos.h5"), {Path("grid"), 0, 1, true, 1, 5.0}};
  const nlohmann::json aggregate = eval::RunGridStage(grid);
  ASSERT_FALSE(aggregate.is_null());
  EXPECT_TRUE(fs::exists(Path("grid/trials.json")));
  EXPECT_TRUE(fs::exists(Path("grid/table.md")));
}

TEST_F(Stages, RefuseAnOutputThatIsOneOfTheirInputsBeforeReadingIt) {
  const std::string model = DataDir() + "/../models/sl-ti.json";
  const std::string config = DataDir() + "/configs/run.json";
  EXPECT_THROW(run::RunRolloutStage({config, model, "A", 3.0, model, {}}), Error);
  EXPECT_THROW(run::RunRolloutStage({config, model, "A", 3.0, config, {}}), Error);
  const std::string member = DataDir() + "/../models/steady-ema/SL-TI-s1/model.h5";
  try {
    run::RunRolloutStage({config, model, "A", 3.0, member, {}});  // an ensemble's member is an input too
    ADD_FAILURE() << "wrote over a member of the ensemble";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--out"), std::string::npos) << e.what();
  }
  EXPECT_THROW(prepare::RunPrepareStage({config, {Path("none.h5")}, config}), Error);
  EXPECT_THROW(record::RunRecordStage({config, config, true}), Error);
  EXPECT_FALSE(fs::exists(Path("none.h5")));
}

}  // namespace
}  // namespace tempo
