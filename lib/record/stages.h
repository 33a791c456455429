// tempo-record's two stages as library calls (apps/tempo_record.cpp is their command line): each checks that
// its output can be written before the work, runs, writes the recording atomically with what made it, and
// returns the JSON summary the tool prints.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "record/import_csv.h"

namespace tempo::record {

// The record config's grid by simulated bilateral teleoperation (recorder.h). The summary: per condition,
// the measured completion time against the command, the QA counters and how many the letter judge passes.
struct RecordJob {
  std::string config_file, out;
  bool quiet = false;  // no progress on stderr
};
nlohmann::json RunRecordStage(const RecordJob& job);

// A real device's CSV logs as one recording (import_csv.h); the robot file is read relative to the working
// directory, then data/.
struct ImportJob {
  ImportOptions options;
  std::string out;
};
nlohmann::json RunImportStage(const ImportJob& job);

}  // namespace tempo::record
