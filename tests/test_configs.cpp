// The shipped configs load and equal the built-in defaults; every bad config of tests/bad_configs (a merge
// patch on the shipped default, also rejected by the JSON Schema in tests/test_schemas.py) is rejected by
// the C++ loader with a message naming the file and the JSON path.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <set>

#include "core/atomic_file.h"
#include "core/version.h"
#include "eval/grid.h"
#include "prepare/prepare.h"
#include "record/record_config.h"
#include "robot/touch_model.h"
#include "run/rollout.h"
#include "sim/sim_config.h"
#include "train/train_config.h"

namespace tempo {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> BadConfigs(const std::string& kind) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(fs::path(TEMPO_SOURCE_DIR) / "tests" / "bad_configs" / kind))
    if (e.path().extension() == ".json") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// Every bad config of `kind`, applied as a merge patch on the shipped default `base_file`, must be rejected
// by `read` with a message that starts with its file name and a JSON path.
void ExpectEachBadConfigRejected(const std::string& kind, const std::string& base_file,
                                 const std::function<void(const nlohmann::json&, const std::string&)>& read) {
  const nlohmann::json base = JsonReader::ParseFile(base_file);
  const auto bad = BadConfigs(kind);
  ASSERT_GE(bad.size(), 5u);
  for (const auto& path : bad) {
    nlohmann::json doc = base;
    doc.merge_patch(JsonReader::ParseFile(path.string()));
    try {
      read(doc, path.filename().string());
      ADD_FAILURE() << path << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path.filename().string() + ": /", 0), 0u) << e.what();
    }
  }
}

TEST(ShippedSimConfig, LoadsAndEqualsTheBuiltInDefaults) {
  const sim::SimConfig loaded = sim::LoadSimConfig(DataDir() + "/configs/sim.json");
  const sim::SimConfig defaults;
  EXPECT_EQ(sim::SimConfigToJson(loaded), sim::SimConfigToJson(defaults));
}

TEST(ShippedSimConfig, RoundTripsThroughJson) {
  const sim::SimConfig c = sim::LoadSimConfig(DataDir() + "/configs/sim.json");
  const nlohmann::json j = sim::SimConfigToJson(c);
  EXPECT_EQ(sim::SimConfigToJson(sim::ReadSimConfig(JsonReader(j, "roundtrip"))), j);
}

TEST(BadSimConfigs, AreEachRejectedWithTheFileAndField) {
  ExpectEachBadConfigRejected(
      "sim", DataDir() + "/configs/sim.json",
      [](const nlohmann::json& doc, const std::string& file) { sim::ReadSimConfig(JsonReader(doc, file)); });
}

TEST(BadRobotConfigs, AreEachRejectedWithTheFileAndField) {
  ExpectEachBadConfigRejected(
      "robot", DataDir() + "/robots/touch.json",
      [](const nlohmann::json& doc, const std::string& file) { robot::RobotParametersFromJson(doc, file); });
}

// The built-in defaults are the configuration of the paper-exact reproduction (record-paper.json: the
// operator's minimum-jerk strokes); the shipped record.json is the same but for the steady operator
// (docs/design.md, "The operator").
TEST(ShippedRecordConfig, ThePapersEqualsTheBuiltInDefaultsAndTheDefaultIsTheSteadyOperator) {
  const record::RecordConfig paper = record::LoadRecordConfig(DataDir() + "/configs/record-paper.json");
  const record::RecordConfig defaults;
  EXPECT_EQ(record::RecordConfigToJson(paper), record::RecordConfigToJson(defaults));
  record::RecordConfig steady = record::LoadRecordConfig(DataDir() + "/configs/record.json");
  EXPECT_EQ(steady.op.time_law, writing::TimeLaw::kSteady);
  EXPECT_EQ(steady.op.start_stop_s, 0.25);
  steady.op.time_law = defaults.op.time_law;
  steady.op.start_stop_s = defaults.op.start_stop_s;
  EXPECT_EQ(record::RecordConfigToJson(steady), record::RecordConfigToJson(defaults));
}

TEST(BadRecordConfigs, AreEachRejectedWithTheFileAndField) {
  ExpectEachBadConfigRejected("record", DataDir() + "/configs/record.json",
                              [](const nlohmann::json& doc, const std::string& file) {
                                record::ReadRecordConfig(JsonReader(doc, file));
                              });
}

// The built-in defaults are the paper's configuration (prepare-paper.json); the shipped prepare.json is the
// recommended recipe's, the same but for the model rate scaled with the command (docs/autonomy.md).
TEST(ShippedPrepareConfig, ThePapersEqualsTheBuiltInDefaultsAndTheDefaultScalesTheRate) {
  const prepare::PrepareConfig paper = prepare::LoadPrepareConfig(DataDir() + "/configs/prepare-paper.json");
  const prepare::PrepareConfig defaults;
  EXPECT_EQ(prepare::PrepareConfigToJson(paper), prepare::PrepareConfigToJson(defaults));
  prepare::PrepareConfig recommended = prepare::LoadPrepareConfig(DataDir() + "/configs/prepare.json");
  EXPECT_EQ(recommended.rate_reference_s, 6.0);
  recommended.rate_reference_s = defaults.rate_reference_s;
  EXPECT_EQ(prepare::PrepareConfigToJson(recommended), prepare::PrepareConfigToJson(defaults));
}

TEST(BadPrepareConfigs, AreEachRejectedWithTheFileAndField) {
  ExpectEachBadConfigRejected("prepare", DataDir() + "/configs/prepare.json",
                              [](const nlohmann::json& doc, const std::string& file) {
                                prepare::ReadPrepareConfig(JsonReader(doc, file));
                              });
}

// The built-in defaults are the paper's (train-paper.json: 8 x 50, whole sequences); the shipped train.json
// is the recommended recipe (3 x 64 on random 2 s windows, noise, the letter's clock, the weights' moving
// average: docs/autonomy.md), which the committed models/ema-ensemble/ were trained with.
TEST(ShippedTrainConfig, ThePapersEqualsTheBuiltInDefaultsAndTheDefaultIsTheRecommendedRecipe) {
  const train::TrainConfig paper = train::LoadTrainConfig(DataDir() + "/configs/train-paper.json");
  const train::TrainConfig defaults;
  EXPECT_EQ(train::TrainConfigToJson(paper), train::TrainConfigToJson(defaults));
  nlohmann::json recommended =
      train::TrainConfigToJson(train::LoadTrainConfig(DataDir() + "/configs/train.json"));
  nlohmann::json committed = train::TrainConfigToJson(
      train::LoadTrainConfig(std::string(TEMPO_SOURCE_DIR) + "/models/ema-ensemble/train-s1.json"));
  recommended.erase("threads");  // how many torch threads, not what is trained
  committed.erase("threads");
  EXPECT_EQ(recommended, committed);
}

TEST(BadTrainConfigs, AreEachRejectedWithTheFileAndField) {
  ExpectEachBadConfigRejected("train", DataDir() + "/configs/train.json",
                              [](const nlohmann::json& doc, const std::string& file) {
                                train::ReadTrainConfig(JsonReader(doc, file));
                              });
}

// tempo-train --variant overrides the config's variant before the layers are checked: one layer is enough
// for SI-TI (the task and time enter the first layer), not for the config's SI-TL.
TEST(TrainConfig, ChecksTheLayersAgainstTheVariantOverride) {
  const nlohmann::json one_layer{{"variant", "SI-TL"}, {"layers", 1}};
  EXPECT_THROW(train::ReadTrainConfig(JsonReader(one_layer, "l1.json")), ConfigError);
  EXPECT_EQ(train::ReadTrainConfig(JsonReader(one_layer, "l1.json"), model::Variant::kSITI).variant,
            model::Variant::kSITI);
  const nlohmann::json si_ti{{"variant", "SI-TI"}, {"layers", 1}};
  try {
    train::ReadTrainConfig(JsonReader(si_ti, "l1.json"), model::Variant::kSLTL);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("l1.json: /layers:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(with --variant SL-TL)"), std::string::npos) << e.what();
  }
}

// run-paper.json is the built-in defaults (the demonstrations' gains in autonomy, the paper-exact
// configuration's record config); the shipped run.json stiffens the replica alone, kp eight times the
// simulator's with kd for a damping ratio of 1 (kd = 2 sqrt(2 kp): docs/results/study-steady-playback.md),
// and is otherwise the same.
TEST(ShippedRunConfig, ThePapersEqualsTheBuiltInDefaultsAndTheDefaultStiffensTheReplica) {
  const run::RunConfig paper = run::LoadRunConfig(DataDir() + "/configs/run-paper.json");
  run::RunConfig defaults;
  defaults.record_source = "configs/record-paper.json";
  EXPECT_EQ(run::RunConfigToJson(paper), run::RunConfigToJson(defaults));
  run::RunConfig stiff = run::LoadRunConfig(DataDir() + "/configs/run.json");
  ASSERT_TRUE(stiff.replica_gains.has_value());
  EXPECT_EQ(stiff.replica_gains->kp, 8.0 * paper.record.sim.gains.kp);
  EXPECT_EQ(stiff.replica_gains->kd, 2.0 * std::sqrt(2.0 * stiff.replica_gains->kp));
  EXPECT_EQ(stiff.replica_gains->kf, paper.record.sim.gains.kf);
  stiff.replica_gains.reset();
  stiff.record_source = defaults.record_source;
  EXPECT_EQ(run::RunConfigToJson(stiff), run::RunConfigToJson(defaults));
}

TEST(BadRunConfigs, AreEachRejectedWithTheFileAndField) {
  ExpectEachBadConfigRejected(
      "run", DataDir() + "/configs/run.json",
      [](const nlohmann::json& doc, const std::string& file) { run::ReadRunConfig(JsonReader(doc, file)); });
}

TEST(ShippedEvaluateConfig, LoadsAndEqualsTheBuiltInDefaults) {
  const eval::EvaluateConfig loaded = eval::LoadEvaluateConfig(DataDir() + "/configs/evaluate.json");
  const eval::EvaluateConfig defaults;
  EXPECT_EQ(eval::EvaluateConfigToJson(loaded), eval::EvaluateConfigToJson(defaults));
}

TEST(BadEvaluateConfigs, AreEachRejectedWithTheFileAndField) {
  ExpectEachBadConfigRejected("evaluate", DataDir() + "/configs/evaluate.json",
                              [](const nlohmann::json& doc, const std::string& file) {
                                eval::ReadEvaluateConfig(JsonReader(doc, file));
                              });
}

TEST(SimConfig, NamesTheFileOfAMissingOrMalformedConfig) {
  EXPECT_THROW(sim::LoadSimConfig("/nonexistent/sim.json"), InputError);
  const std::string empty = ::testing::TempDir() + "tempo_empty.json";
  WriteTextFileAtomically(empty, "  \n");
  try {
    sim::LoadSimConfig(empty);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("file is empty"), std::string::npos);
  }
}

// Each config key is written three times: its reader, its *ToJson (what outputs record as their provenance)
// and its schema (the docs). The keys that *ToJson writes for the built-in defaults are the schema's, level
// by level, so a key added to one of the three and not the others is found here: written but undocumented,
// or documented but never written back. `only_when_set`: the JSON paths of keys written only when a config
// sets them.
// A schema node with its references followed, and the file it is in (whose definitions its own references
// name).
struct SchemaAt {
  nlohmann::json node;
  nlohmann::json file;
};

SchemaAt SchemaNode(const nlohmann::json& node, const nlohmann::json& file) {
  if (node.contains("$ref")) {
    const std::string ref = node["$ref"].get<std::string>();
    if (ref.rfind("#/", 0) == 0)
      return SchemaNode(file.at(nlohmann::json::json_pointer(ref.substr(1))), file);
    const nlohmann::json other = JsonReader::ParseFile(std::string(TEMPO_SOURCE_DIR) + "/schemas/" + ref);
    return SchemaNode(other, other);
  }
  for (const char* alternatives : {"oneOf", "anyOf"})
    if (node.contains(alternatives))
      for (const auto& a : node[alternatives]) {
        SchemaAt resolved = SchemaNode(a, file);
        if (resolved.node.contains("properties")) return resolved;
      }
  return {node, file};
}

void ExpectKeysAsSchema(const nlohmann::json& written, const SchemaAt& at, const std::string& where,
                        const std::set<std::string>& only_when_set) {
  const SchemaAt schema = SchemaNode(at.node, at.file);
  if (!written.is_object() || !schema.node.contains("properties")) return;
  const nlohmann::json& properties = schema.node["properties"];
  for (const auto& [key, value] : written.items()) {
    if (!properties.contains(key)) {
      ADD_FAILURE() << where << "/" << key << ": written back but not in the schema";
      continue;
    }
    ExpectKeysAsSchema(value, {properties[key], schema.file}, where + "/" + key, only_when_set);
  }
  for (const auto& [key, value] : properties.items())
    if (!written.contains(key) && !only_when_set.count(where + "/" + key))
      ADD_FAILURE() << where << "/" << key << ": in the schema but never written back";
}

void ExpectKeysAsSchema(const nlohmann::json& written, const nlohmann::json& schema, const std::string& where,
                        const std::set<std::string>& only_when_set) {
  ExpectKeysAsSchema(written, SchemaAt{schema, schema}, where, only_when_set);
}

// A config described once (core/config_fields.h): each described key is the schema's, of the schema's type,
// with the schema's bounds (minimum, maximum, exclusiveMinimum; an array's on its items) and choices (enum),
// so that the range a reader enforces is the one the docs state.
void ExpectFieldsAsSchema(const FieldList& fields, const nlohmann::json& schema, const std::string& where) {
  for (const FieldSpec& f : fields.specs()) {
    SchemaAt at = SchemaNode(schema, schema);
    std::string rest = f.path.substr(1);
    for (size_t slash; (slash = rest.find('/')) != std::string::npos; rest = rest.substr(slash + 1))
      at = SchemaNode(at.node["properties"][rest.substr(0, slash)], at.file);
    ASSERT_TRUE(at.node["properties"].contains(rest))
        << where << f.path << ": described but not in the schema";
    nlohmann::json key = at.node["properties"][rest];
    if (key.contains("$ref") && key["$ref"].get<std::string>().rfind("#/", 0) == 0)  // within the schema
      key = at.file.at(nlohmann::json::json_pointer(key["$ref"].get<std::string>().substr(1)));
    if (!(f.type == "string" && key.contains("enum") && !key.contains("type"))) {  // an enum needs no type
      EXPECT_EQ(key.value("type", ""), f.type) << where << f.path;
    }
    if (f.type == "array") key = key["items"];
    const bool bounded_low = std::isfinite(f.range.lo), bounded_high = std::isfinite(f.range.hi);
    EXPECT_EQ(key.contains(f.range.open_low ? "exclusiveMinimum" : "minimum"), bounded_low)
        << where << f.path;
    if (bounded_low) {
      EXPECT_EQ(key.value(f.range.open_low ? "exclusiveMinimum" : "minimum", 0.0), f.range.lo)
          << where << f.path;
    }
    EXPECT_EQ(key.contains("maximum"), bounded_high) << where << f.path;
    if (bounded_high) {
      EXPECT_EQ(key.value("maximum", 0.0), f.range.hi) << where << f.path;
    }
    if (!f.choices.empty()) {
      EXPECT_EQ(key["enum"], nlohmann::json(f.choices)) << where << f.path;
    }
  }
}

TEST(ConfigFields, DescribedKeysHaveTheSchemasTypesBoundsAndChoices) {
  // `kind`'s schema against what `describe` lists, `keys` of them (a description that lost keys fails too).
  auto expect = [](const std::string& kind, const std::function<void(Fields&)>& describe, size_t keys) {
    FieldList fields;
    describe(fields);
    EXPECT_EQ(fields.specs().size(), keys) << kind;
    ExpectFieldsAsSchema(
        fields, JsonReader::ParseFile(std::string(TEMPO_SOURCE_DIR) + "/schemas/" + kind + ".schema.json"),
        kind);
  };
  prepare::PrepareConfig prepare;
  expect(
      "prepare", [&](Fields& f) { prepare::DescribePrepareConfig(f, prepare); }, 10);
  train::TrainConfig train;
  expect(
      "train", [&](Fields& f) { train::DescribeTrainConfig(f, train); }, 19);
  sim::SimConfig sim;
  expect(
      "sim", [&](Fields& f) { sim::DescribeSimConfig(f, sim); }, 20);
  eval::EvaluateConfig evaluate;
  expect(
      "evaluate", [&](Fields& f) { eval::DescribeEvaluateConfig(f, evaluate); }, 6);
  record::RecordConfig record;
  expect(
      "record",
      [&](Fields& f) {
        record::DescribeRecordConfig(f, record);
        f.Object("operator", [&](Fields& o) { record::DescribeOperatorConfig(o, record.op); });
      },
      23);
  judge::JudgeConfig judge;
  expect(
      "judge", [&](Fields& f) { judge::DescribeJudgeConfig(f, judge); }, 20);
  run::RunConfig run;
  expect(
      "run", [&](Fields& f) { run::DescribeRunConfig(f, run); }, 7);
  robot::RobotParameters robot;
  expect(
      "robot", [&](Fields& f) { robot::DescribeRobotParameters(f, robot); }, 25);
}

TEST(ConfigKeys, WrittenBackAreTheSchemasForEveryConfig) {
  auto schema = [](const std::string& kind) {
    return JsonReader::ParseFile(std::string(TEMPO_SOURCE_DIR) + "/schemas/" + kind + ".schema.json");
  };
  ExpectKeysAsSchema(sim::SimConfigToJson(sim::SimConfig{}), schema("sim"), "sim", {});
  // The steady time law is written only where it is on (the default operator's recordings read as before it).
  ExpectKeysAsSchema(record::RecordConfigToJson(record::RecordConfig{}), schema("record"), "record",
                     {"record/operator/time_law", "record/operator/start_stop_s", "record/device"});
  ExpectKeysAsSchema(prepare::PrepareConfigToJson(prepare::PrepareConfig{}), schema("prepare"), "prepare",
                     {});
  // Noise per quantity only where a quantity has its own level.
  ExpectKeysAsSchema(train::TrainConfigToJson(train::TrainConfig{}), schema("train"), "train",
                     {"train/input_noise_by_quantity/q_rad", "train/input_noise_by_quantity/dq_radps",
                      "train/input_noise_by_quantity/tau_res_Nm"});
  ExpectKeysAsSchema(run::RunConfigToJson(run::LoadRunConfig(DataDir() + "/configs/run-paper.json")),
                     schema("run"), "run", {"run/replica_gains", "run/device"});
  ExpectKeysAsSchema(eval::EvaluateConfigToJson(eval::EvaluateConfig{}), schema("evaluate"), "evaluate", {});
  ExpectKeysAsSchema(robot::RobotParametersToJson(robot::RobotParameters{}), schema("robot"), "robot", {});
}

}  // namespace
}  // namespace tempo
