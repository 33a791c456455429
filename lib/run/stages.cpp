#include "run/stages.h"

#include "core/atomic_file.h"
#include "core/progress.h"
#include "core/provenance.h"
#include "core/stop_signal.h"
#include "core/version.h"
#include "data/recording.h"
#include "model/artifact.h"

namespace tempo::run {

nlohmann::json RunRolloutStage(const RolloutJob& job) {
  CheckOutputIsNoInput("--out", job.out, {{"--model", job.model_file}, {"--config", job.config_file}});
  const RunConfig config = LoadRunConfig(job.config_file);
  const model::ModelArtifact model = model::ReadModel(job.model_file);
  CheckOutputIsNoInput("--out", job.out, model::MemberInputs(model, "--model"));
  CheckCanCreate(job.out);
  RolloutResult r;
  {
    const StopSignals stop_signals;  // SIGINT/SIGTERM: the replica held at the next tick, the rollout written
    r = Rollout(model, job.model_file, config, job.task, job.commanded_time_s, job.options);
  }
  nlohmann::json summary = RolloutSummary(r);
  summary["out"] = job.out;
  summary["model"] = job.model_file;
  data::Recording rec;
  rec.rate_hz = config.record.sim.rates.control_hz;
  rec.source = "rollout";
  // The files the rollout read: the model (and an ensemble's members), the run config, and the robot and
  // letter files its record config names (whose values are in record_config).
  Provenance made("tempo-run", {{"config_file", job.config_file},
                                {"config", RunConfigToJson(config)},
                                {"record_config", record::RecordConfigToJson(config.record)},
                                {"task", job.task},
                                {"time_s", job.commanded_time_s},
                                {"seed", job.options.perturbation.seed},
                                {"realtime", job.options.realtime},
                                {"summary", summary}});
  made.Read(job.model_file).Read(job.config_file);
  for (const std::string& member : model.member_files) made.Read(member);
  for (const std::string& named : NamedFiles(config, {job.task})) made.Read(named, ResolveDataPath(named));
  made.StampOn(rec);
  rec.demos.push_back(std::move(r.log));
  data::WriteRecording(job.out, rec);
  if (r.EndedEarly())  // the device lost or a signal: the rollout is written, and the run failed
    throw RolloutEndedEarly(
        r.ended_early.reason == "interrupted" ? ExitCode::kInterrupted : ExitCode::kRuntimeFault,
        r.ended_early.detail + "; the replica held at " + nlohmann::json(r.ended_early.at_s).dump() +
            " s, the rollout written to " + job.out,
        summary);
  return summary;
}

nlohmann::json RunPlaybackStage(const PlaybackJob& job) {
  const PlaybackOptions& o = job.options;
  CheckOutputIsNoInput("--out", job.out, {{"--demos", job.demos_file}, {"--config", job.config_file}});
  const RunConfig config = LoadRunConfig(job.config_file);
  const data::Recording demos = data::ReadRecording(job.demos_file);
  CheckCanCreate(job.out);
  const long total = PlaybackCount(demos, o);
  Progress progress("tempo-run playback", total, job.quiet);
  PlaybackResult r =
      PlayBack(demos, job.demos_file, config, o, [&](int done, int) { progress.Update(done, ""); });
  progress.Finish(total);
  const nlohmann::json summary{{"out", job.out},     {"played", r.played},
                               {"passed", r.passed}, {"written", r.recording.demos.size()},
                               {"failed", r.failed}, {"dropped", r.dropped}};
  Provenance("tempo-run playback", {{"config_file", job.config_file},
                                    {"config", RunConfigToJson(config)},
                                    {"tasks", o.tasks},
                                    {"times_s", o.times_s},
                                    {"per_time", o.per_time},
                                    {"seed", o.seed},
                                    {"keep_failed", o.keep_failed},
                                    {"min_per_time", o.min_per_time},
                                    {"summary", summary}})
      .Read(job.demos_file)
      .Read(job.config_file)
      .StampOn(r.recording);
  if (r.recording.demos.empty())
    throw DataError(job.demos_file, "/data",
                    "no task and time with " + std::to_string(o.min_per_time) +
                        " playbacks the judge passes (of " + std::to_string(r.played) +
                        " played); nothing written (--keep-failed keeps them)");
  data::WriteRecording(job.out, r.recording);
  return summary;
}

nlohmann::json RunCorrectionStage(const CorrectionJob& job) {
  CheckOutputIsNoInput(
      "--out", job.out,
      {{"--model", job.model_file}, {"--config", job.config_file}, {"--record", job.record_file}});
  RunConfig config = LoadRunConfig(job.config_file);
  if (!job.record_file.empty())
    ReplaceRecordConfig(config, record::LoadRecordConfig(job.record_file), job.record_file);
  const model::ModelArtifact model = model::ReadModel(job.model_file);
  CheckOutputIsNoInput("--out", job.out, model::MemberInputs(model, "--model"));
  CheckCanCreate(job.out);
  const long total = CorrectionCount(config);
  Progress progress("tempo-run correct", total, job.quiet);
  CorrectionResult r = RecordCorrected(model, job.model_file, config, job.options,
                                       [&](int done, int) { progress.Update(done, ""); });
  progress.Finish(total);
  const nlohmann::json summary{
      {"out", job.out},         {"model", job.model_file}, {"share", job.options.model_share},
      {"recorded", r.recorded}, {"passed", r.passed},      {"handed_back", r.holds}};
  Provenance made("tempo-run correct", {{"config_file", job.config_file},
                                        {"config", RunConfigToJson(config)},
                                        {"record_config", record::RecordConfigToJson(config.record)},
                                        {"share", job.options.model_share},
                                        {"seed", job.options.seed},
                                        {"lead_s", job.options.lead_s},
                                        {"summary", summary}});
  made.Read(job.model_file).Read(job.config_file);
  for (const std::string& member : model.member_files) made.Read(member);
  if (!job.record_file.empty()) made.Read(job.record_file);
  made.StampOn(r.recording);
  data::WriteRecording(job.out, r.recording);
  return summary;
}

}  // namespace tempo::run
