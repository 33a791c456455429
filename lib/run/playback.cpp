#include "run/playback.h"

#include <algorithm>

#include "record/recorder.h"

namespace tempo::run {

namespace {

std::vector<std::string> TasksOf(const data::Recording& demos, const PlaybackOptions& o) {
  std::vector<std::string> tasks = o.tasks;
  if (tasks.empty())
    for (const data::Demonstration& d : demos.demos)
      if (std::find(tasks.begin(), tasks.end(), d.task) == tasks.end()) tasks.push_back(d.task);
  return tasks;
}

}  // namespace

int PlaybackCount(const data::Recording& demos, const PlaybackOptions& o) {
  return static_cast<int>(TasksOf(demos, o).size() * o.times_s.size()) * o.per_time;
}

PlaybackResult PlayBack(const data::Recording& demos, const std::string& demos_file, const RunConfig& config,
                        const PlaybackOptions& o, const std::function<void(int, int)>& on_done) {
  PlaybackResult r;
  r.recording.rate_hz = config.record.sim.rates.control_hz;
  r.recording.source = "playback";
  const std::vector<std::string> tasks = TasksOf(demos, o);
  const int total = PlaybackCount(demos, o);
  for (const std::string& task : tasks)
    for (double T : o.times_s) {
      std::vector<data::Demonstration> kept;
      for (int k = 0; k < o.per_time; ++k) {
        RolloutOptions ro;
        ro.perturbation = DrawPerturbation(PerturbationRanges{},
                                           static_cast<uint64_t>(record::DemoSeed(o.seed, task, T, k)));
        RolloutResult p = RolloutBaseline(demos, demos_file, config, task, T, k, ro);
        if (p.EndedEarly()) throw device::DeviceLost(p.ended_early.detail);
        ++r.played;
        if (p.verdict.success || o.keep_failed) {
          data::Demonstration& d = p.log;
          d.task = task;
          d.commanded_time_s = T;
          d.trial = k;
          d.measured_time_s = std::isfinite(p.verdict.completion_time_s) ? p.verdict.completion_time_s : -1.0;
          kept.push_back(std::move(d));
        }
        r.passed += p.verdict.success ? 1 : 0;
        if (!p.verdict.success)
          r.failed.push_back(
              {{"task", task}, {"time_s", T}, {"trial", k}, {"reason", judge::ReasonName(p.verdict.reason)}});
        if (on_done) on_done(r.played, total);
      }
      if (static_cast<int>(kept.size()) < o.min_per_time) {
        if (!kept.empty()) r.dropped.push_back({{"task", task}, {"time_s", T}, {"kept", kept.size()}});
        continue;
      }
      for (data::Demonstration& d : kept) r.recording.demos.push_back(std::move(d));
    }
  return r;
}

}  // namespace tempo::run
