#include "record/record_config.h"

#include "core/version.h"

namespace tempo::record {

void DescribeOperatorConfig(Fields& f, writing::OperatorConfig& o) {
  f.Number("hand_stiffness_Npm", o.hand_stiffness_Npm, Range::Positive());
  f.Number("hand_damping_Nspm", o.hand_damping_Nspm, Range::NonNegative());
  f.Number("lag_correction_s", o.lag_correction_s, Range::Closed(0.0, 10.0));
  f.Number("lag_push_max_N", o.lag_push_max_N, Range::Closed(0.0, 5.0));
  f.Number("press_depth_mm", o.press_depth_mm, Range::Closed(0.0, 20.0));
  f.Number("lift_height_mm", o.lift_height_mm, Range::Closed(0.5, 50.0));
  f.Number("segment_overhead_mm", o.segment_overhead_mm, Range::NonNegative());
  f.Number("idle_before_s", o.idle_before_s, Range::Closed(0.0, 10.0));
  f.Number("tail_s", o.tail_s, Range::Closed(0.0, 10.0));
  f.Pair("letter_center_m", o.letter_center_m, Range::Closed(-0.5, 0.5));
  f.Object("variability", [&](Fields& v) {
    auto& var = o.variability;
    v.Number("completion_time_fraction", var.completion_time_fraction, Range::Closed(0.0, 0.3));
    v.Number("segment_time_fraction", var.segment_time_fraction, Range::Closed(0.0, 0.3));
    v.Number("placement_mm", var.placement_mm, Range::Closed(0.0, 10.0));
    v.Number("scale_fraction", var.scale_fraction, Range::Closed(0.0, 0.3));
    v.Number("stroke_offset_mm", var.stroke_offset_mm, Range::Closed(0.0, 5.0));
    v.Number("press_depth_fraction", var.press_depth_fraction, Range::Closed(0.0, 0.5));
    v.Number("start_pose_rad", var.start_pose_rad, Range::Closed(0.0, 0.1));
  });
  f.Object("disturbance", [&](Fields& d) {
    d.Number("force_N", o.disturbance.force_N, Range::Closed(0.0, 5.0));
    d.Number("pulse_s", o.disturbance.pulse_s, Range::Closed(0.01, 2.0));
    d.Number("interval_s", o.disturbance.interval_s, Range::Closed(0.05, 60.0));
    d.Require(o.disturbance.pulse_s <= o.disturbance.interval_s, "pulse_s",
              "a pulse must fit in its interval (pulse_s <= interval_s)");
  });
}

writing::OperatorConfig ReadOperatorConfig(JsonReader r) {
  writing::OperatorConfig o;
  FieldReader fields(r);
  DescribeOperatorConfig(fields, o);
  EnumChoice(fields, "time_law", o.time_law, writing::TimeLawNames());
  r.Read("start_stop_s", o.start_stop_s, Need::kOptional, Range::Closed(0.01, 5.0));
  r.Finish();
  return o;
}

nlohmann::json OperatorConfigToJson(const writing::OperatorConfig& o) {
  nlohmann::json j = nlohmann::json::object();
  FieldWriter fields(j);
  writing::OperatorConfig copy = o;
  DescribeOperatorConfig(fields, copy);
  // The steady time law only where it is on: the default operator's config, and so the recordings and
  // grids made with it, read as before the option existed.
  if (o.time_law == writing::TimeLaw::kSteady) {
    j["time_law"] = writing::TimeLawName(o.time_law);
    j["start_stop_s"] = o.start_stop_s;
  }
  return j;
}

void DescribeRecordConfig(Fields& f, RecordConfig& c) {
  f.Text("letters_dir", c.letters_dir);
  f.Integer("repetitions", c.repetitions, Range::Closed(1, 10000));
  f.Integer64("seed", c.seed, Range::Closed(0.0, 9.0e15));
}

RecordConfig ReadRecordConfig(JsonReader r) {
  RecordConfig c;
  const std::string sim_source = r.FileOrInline(
      "sim", "sim config", [&](const std::string& f) { c.sim = sim::LoadSimConfig(ResolveDataPath(f)); },
      [&](JsonReader inline_config) { c.sim = sim::ReadSimConfig(inline_config); });
  if (!sim_source.empty()) c.sim_source = sim_source;
  c.op = ReadOperatorConfig(r.Object("operator", Need::kOptional));
  c.judge = judge::ReadJudgeConfig(r.Object("judge", Need::kOptional));
  FieldReader fields(r);
  DescribeRecordConfig(fields, c);
  c.judge.letters_dir = c.letters_dir;
  if (const nlohmann::json* g = r.Raw("grid", Need::kOptional)) {
    if (!g->is_array() || g->empty())
      r.Fail("grid", "expected a non-empty array of {task, completion_times_s}");
    c.grid.clear();
    for (size_t i = 0; i < g->size(); ++i) {
      JsonReader e((*g)[i], r.file(), r.PathOf("grid") + "/" + std::to_string(i));
      GridEntry entry;
      e.ReadChoice("task", entry.task, Need::kRequired, {"A", "B", "C"});
      e.Read("completion_times_s", entry.completion_times_s, Need::kRequired, Range{0.0, 60.0, true}, 1);
      e.Finish();
      c.grid.push_back(std::move(entry));
    }
  }
  c.device = device::ReadLink(r, "device");
  r.Finish();
  return c;
}

RecordConfig LoadRecordConfig(const std::string& file) {
  const nlohmann::json j = JsonReader::ParseFile(file);
  return ReadRecordConfig(JsonReader(j, file));
}

nlohmann::json RecordConfigToJson(const RecordConfig& c) {
  nlohmann::json grid = nlohmann::json::array();
  for (const auto& g : c.grid)
    grid.push_back({{"task", g.task}, {"completion_times_s", g.completion_times_s}});
  nlohmann::json j{{"sim", sim::SimConfigToJson(c.sim)},
                   {"operator", OperatorConfigToJson(c.op)},
                   {"judge", judge::JudgeConfigToJson(c.judge)},
                   {"grid", grid}};
  FieldWriter fields(j);
  RecordConfig copy = c;
  DescribeRecordConfig(fields, copy);
  if (c.device) j["device"] = device::LinkToJson(*c.device);
  return j;
}

}  // namespace tempo::record
