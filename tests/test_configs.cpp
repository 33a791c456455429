// The shipped configs load and equal the built-in defaults; every bad config of tests/bad_configs (a merge
// patch on the shipped default, also rejected by the JSON Schema in tests/test_schemas.py) is rejected by
// the C++ loader with a message naming the file and the JSON path.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/atomic_file.h"
#include "core/version.h"
#include "record/record_config.h"
#include "sim/sim_config.h"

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
  const nlohmann::json base = JsonReader::ParseFile(DataDir() + "/configs/sim.json");
  const auto bad = BadConfigs("sim");
  ASSERT_GE(bad.size(), 5u);
  for (const auto& path : bad) {
    nlohmann::json doc = base;
    doc.merge_patch(JsonReader::ParseFile(path.string()));
    try {
      sim::ReadSimConfig(JsonReader(doc, path.filename().string()));
      ADD_FAILURE() << path << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path.filename().string() + ": /", 0), 0u) << e.what();
    }
  }
}

TEST(BadRobotConfigs, AreEachRejectedWithTheFileAndField) {
  const auto bad = BadConfigs("robot");
  ASSERT_GE(bad.size(), 5u);
  for (const auto& path : bad) {
    const nlohmann::json patch = JsonReader::ParseFile(path.string());
    nlohmann::json doc = JsonReader::ParseFile(DataDir() + "/robots/touch.json");
    doc.merge_patch(patch);
    try {
      robot::RobotParametersFromJson(doc, path.filename().string());
      ADD_FAILURE() << path << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path.filename().string() + ": /", 0), 0u) << e.what();
    }
  }
}

TEST(ShippedRecordConfig, LoadsAndEqualsTheBuiltInDefaults) {
  const record::RecordConfig loaded = record::LoadRecordConfig(DataDir() + "/configs/record.json");
  const record::RecordConfig defaults;
  EXPECT_EQ(record::RecordConfigToJson(loaded), record::RecordConfigToJson(defaults));
}

TEST(BadRecordConfigs, AreEachRejectedWithTheFileAndField) {
  const nlohmann::json base = JsonReader::ParseFile(DataDir() + "/configs/record.json");
  const auto bad = BadConfigs("record");
  ASSERT_GE(bad.size(), 5u);
  for (const auto& path : bad) {
    nlohmann::json doc = base;
    doc.merge_patch(JsonReader::ParseFile(path.string()));
    try {
      record::ReadRecordConfig(JsonReader(doc, path.filename().string()));
      ADD_FAILURE() << path << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path.filename().string() + ": /", 0), 0u) << e.what();
    }
  }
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

}  // namespace
}  // namespace tempo
