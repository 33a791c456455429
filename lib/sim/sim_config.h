// The simulator's config: which robot parameter file (with overrides), rates, control gains and cut-offs,
// the nominal model's mismatch, sensors and the paper. Loaded strictly; documented by
// schemas/sim.schema.json.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "control/bilateral.h"
#include "core/config_fields.h"
#include "core/json_reader.h"
#include "core/rates.h"
#include "sim/arm.h"
#include "sim/paper_contact.h"

namespace tempo::sim {

struct SimConfig {
  std::string robot_file = "robots/touch.json";               // relative to data/ unless absolute
  nlohmann::json robot_overrides = nlohmann::json::object();  // JSON merge patch on the parameter file
  Rates rates;
  control::BilateralGains gains;
  ArmConfig arm;
  PaperParameters paper;
  // The robot file as robot_overrides patch it, read once with the config (ReadSimConfig) and shared by its
  // copies; null for a config built in code, or when the file could not be read (LoadRobotOf then says why).
  std::shared_ptr<const robot::RobotParameters> robot;
};

// Strict read of a sim config object (every key optional, defaults as above).
// The config's keys described once (core/config_fields.h); `robot` and `robot_overrides` (a merge patch on
// the robot file, read with it) are read and written beside it.
void DescribeSimConfig(Fields& fields, SimConfig& c);
SimConfig ReadSimConfig(JsonReader reader);
SimConfig LoadSimConfig(const std::string& file);
nlohmann::json SimConfigToJson(const SimConfig& c);
// The plant truth the config names: the parameters read with the config, else read now. Throws InputError
// naming the robot file (and the overrides) when it is bad.
robot::RobotParameters LoadRobotOf(const SimConfig& c);

}  // namespace tempo::sim
