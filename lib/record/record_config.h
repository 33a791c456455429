// tempo-record's config (schemas/record.schema.json): the simulator, the operator, the judge's stroke
// segmentation (for the measured completion time) and the grid of demonstrations. Default: the paper's
// Table I, ten demonstrations each of A at 3, 6, 9 s, B at 4, 7, 10 s and C at 2, 5, 8 s.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/config_fields.h"
#include "device/link.h"
#include "judge/judge.h"
#include "sim/sim_config.h"
#include "writing/plan.h"

namespace tempo::record {

struct GridEntry {
  std::string task;
  std::vector<double> completion_times_s;
};

struct RecordConfig {
  sim::SimConfig sim;
  std::string sim_source = "default";  // the file "sim" named, or "inline"
  writing::OperatorConfig op;
  judge::JudgeConfig judge;
  std::string letters_dir = "letters";
  std::vector<GridEntry> grid{{"A", {3.0, 6.0, 9.0}}, {"B", {4.0, 7.0, 10.0}}, {"C", {2.0, 5.0, 8.0}}};
  int repetitions = 10;
  int64_t seed = 1;
  // The pair's devices: the simulator's Touch in process unless set (device/link.h); the link opens both
  // arms, the primary with the operator's hand and the replica with the paper.
  std::optional<device::DeviceLink> device;
};

// The record config's own keys described once (core/config_fields.h): letters_dir, repetitions, seed. `sim`
// (a file or inline), `operator` and `judge` (described in their own), `grid` (an array of objects) and
// `device` are read and written beside them.
void DescribeRecordConfig(Fields& fields, RecordConfig& c);
RecordConfig ReadRecordConfig(JsonReader reader);
RecordConfig LoadRecordConfig(const std::string& file);
nlohmann::json RecordConfigToJson(const RecordConfig& c);
// The operator's keys described once (core/config_fields.h); `time_law` and `start_stop_s` (written only for
// the steady law) are read and written beside it.
void DescribeOperatorConfig(Fields& fields, writing::OperatorConfig& o);
writing::OperatorConfig ReadOperatorConfig(JsonReader reader);
nlohmann::json OperatorConfigToJson(const writing::OperatorConfig& o);

}  // namespace tempo::record
