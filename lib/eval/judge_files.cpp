#include "eval/judge_files.h"

#include "core/error.h"
#include "data/recording.h"
#include "record/recorder.h"

namespace tempo::eval {

std::vector<JudgedGroup> JudgeFiles(const std::vector<std::string>& files, const judge::Judge& judge,
                                    const JudgeFilesOptions& options) {
  std::vector<data::Recording> recordings;
  for (const std::string& file : files) {
    recordings.push_back(data::ReadRecording(file));
    for (const data::Demonstration& d : recordings.back().demos) {
      const std::string task = options.task.value_or(d.task);
      if (!judge.Knows(task))
        throw DataError(
            file, "/data/" + d.group + "/task",
            "expected a letter the judge has a template for (A, B or C), got '" + task + "' (give --task)");
    }
  }
  std::vector<JudgedGroup> out;
  for (size_t f = 0; f < files.size(); ++f)
    for (const data::Demonstration& d : recordings[f].demos) {
      JudgedGroup g;
      g.file = files[f];
      g.group = d.group;
      g.source = recordings[f].source;
      g.task = options.task.value_or(d.task);
      g.commanded_time_s = options.commanded_time_s.value_or(d.commanded_time_s);
      g.verdict = judge.Evaluate(record::PenTraceOf(d), g.task, g.commanded_time_s);
      out.push_back(std::move(g));
    }
  return out;
}

nlohmann::json JudgedGroupToJson(const JudgedGroup& g) {
  nlohmann::json j = {{"file", g.file},
                      {"group", g.group},
                      {"source", g.source},
                      {"task", g.task},
                      {"commanded_time_s", g.commanded_time_s}};
  j.update(judge::VerdictToJson(g.verdict));
  return j;
}

}  // namespace tempo::eval
