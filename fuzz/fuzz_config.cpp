// libFuzzer target (make fuzz): the bytes as a JSON config, given to every config loader the tools use
// (record, sim, robot, prepare, train, run, evaluate), as the tools give them a file. Each loader must accept
// the config or throw tempo's InputError; any other exception, a crash or a sanitizer report is a finding.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "core/json_reader.h"
#include "eval/grid.h"
#include "prepare/prepare.h"
#include "record/record_config.h"
#include "robot/touch_model.h"
#include "run/rollout.h"
#include "sim/sim_config.h"
#include "train/train_config.h"

namespace {

constexpr const char* kFile = "fuzz.json";

void Load(const std::function<void()>& load) {
  try {
    load();
  } catch (const tempo::InputError&) {
    // A clear rejection: what a bad config must give.
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tempo;
  nlohmann::json doc;
  try {
    doc = JsonReader::Parse(std::string(reinterpret_cast<const char*>(data), size), kFile);
  } catch (const ConfigError&) {
    return 0;
  }
  Load([&] { record::ReadRecordConfig(JsonReader(doc, kFile)); });
  Load([&] { sim::ReadSimConfig(JsonReader(doc, kFile)); });
  Load([&] { robot::RobotParametersFromJson(doc, kFile); });
  Load([&] { prepare::ReadPrepareConfig(JsonReader(doc, kFile)); });
  Load([&] { train::ReadTrainConfig(JsonReader(doc, kFile)); });
  Load([&] { run::ReadRunConfig(JsonReader(doc, kFile)); });
  Load([&] { eval::ReadEvaluateConfig(JsonReader(doc, kFile)); });
  return 0;
}
