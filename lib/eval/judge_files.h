// `tempo-evaluate judge`: the letter judge (judge/judge.h) over every group of recordings, whatever made
// them: tempo-record's demonstrations, `tempo-record import`'s device logs, tempo-run's and a grid's
// rollouts, or traces converted from elsewhere (scripts/judge_labels.py to-recording).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "judge/judge.h"

namespace tempo::eval {

struct JudgeFilesOptions {
  std::optional<std::string> task;         // judge every group against this letter (default: its task)
  std::optional<double> commanded_time_s;  // and this completion-time command (default: its own)
};

struct JudgedGroup {
  std::string file, group, source;  // source: the recording's ("simulation", "import", "rollout")
  std::string task;
  double commanded_time_s = 0.0;
  judge::Verdict verdict;
};

// Reads every file (data::ReadRecording's checks) before judging any, so that a bad file ends the command
// before output. Throws DataError naming the file and the group: a task the judge has no template for, an
// unreadable or inconsistent recording.
std::vector<JudgedGroup> JudgeFiles(const std::vector<std::string>& files, const judge::Judge& judge,
                                    const JudgeFilesOptions& options);

// One line of the command's output: file, group, task, commanded_time_s, then the verdict's fields.
nlohmann::json JudgedGroupToJson(const JudgedGroup& g);

}  // namespace tempo::eval
