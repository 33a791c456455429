#include "record/stages.h"

#include "core/atomic_file.h"
#include "core/progress.h"
#include "core/provenance.h"
#include "core/version.h"
#include "record/recorder.h"

namespace tempo::record {

nlohmann::json RunRecordStage(const RecordJob& job) {
  CheckOutputIsNoInput("--out", job.out, {{"--config", job.config_file}});
  const RecordConfig config = LoadRecordConfig(job.config_file);
  CheckCanCreate(job.out);  // now, not after the whole grid
  const size_t total = ExpandGrid(config).size();
  Progress progress("tempo-record", static_cast<long>(total), job.quiet);
  data::Recording rec = RecordGrid(config, [&](size_t i, const data::Demonstration& d) {
    progress.Update(static_cast<long>(i + 1),
                    d.task + " " + std::to_string(d.commanded_time_s).substr(0, 4) + " s");
  });
  progress.Finish(static_cast<long>(total));
  Provenance("tempo-record", {{"config_file", job.config_file}, {"config", RecordConfigToJson(config)}})
      .Read(job.config_file)
      .StampOn(rec);
  data::WriteRecording(job.out, rec);
  return {{"out", job.out},
          {"demonstrations", rec.demos.size()},
          {"conditions", ConditionSummary(rec, judge::Judge(config.judge))}};
}

nlohmann::json RunImportStage(const ImportJob& job) {
  const std::string robot_path = ResolveDataPath(job.options.robot_file);
  std::vector<std::pair<std::string, std::string>> inputs_named{{"--robot", robot_path}};
  for (const std::string& f : job.options.files) inputs_named.push_back({"files", f});
  CheckOutputIsNoInput("--out", job.out, inputs_named);
  const robot::RobotModel robot(robot::LoadRobotParameters(robot_path));
  CheckCanCreate(job.out);  // now, not after reading every log
  const data::Recording rec = ImportCsvRecording(job.options, robot);
  data::WriteRecording(job.out, rec);
  return {{"out", job.out}, {"demonstrations", rec.demos.size()}, {"source", "import"}};
}

}  // namespace tempo::record
