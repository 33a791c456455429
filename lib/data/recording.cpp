#include "data/recording.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "data/hdf5.h"

namespace tempo::data {

namespace {

const char* const kJointNames[] = {"q1", "q2", "q3"};

void WriteTrace(h5::Writer& w, const std::string& path, const Trace& t, const char* unit) {
  w.WriteMatrix(path, t.data(), t.rows(), 3);
  w.SetAttr(path, "unit", std::string(unit));
}

void WriteRobot(h5::Writer& w, const std::string& group, const RobotTrace& r) {
  WriteTrace(w, group + "/q_rad", r.q_rad, "rad");
  WriteTrace(w, group + "/dq_radps", r.dq_radps, "rad/s");
  WriteTrace(w, group + "/tau_res_Nm", r.tau_res_Nm, "N m");
  WriteTrace(w, group + "/tau_ref_Nm", r.tau_ref_Nm, "N m");
}

Trace ReadTrace(const h5::Reader& r, const std::string& path, Eigen::Index rows) {
  const h5::Matrix m = r.ReadMatrix(path, 3);
  if (m.rows != rows) {
    throw DataError(
        r.path(), path,
        "expected " + std::to_string(rows) + " rows (the length of t_s), got " + std::to_string(m.rows));
  }
  Trace t(m.rows, 3);
  std::copy(m.data.begin(), m.data.end(), t.data());
  return t;
}

RobotTrace ReadRobot(const h5::Reader& r, const std::string& group, Eigen::Index rows) {
  RobotTrace t;
  t.q_rad = ReadTrace(r, group + "/q_rad", rows);
  t.dq_radps = ReadTrace(r, group + "/dq_radps", rows);
  t.tau_res_Nm = ReadTrace(r, group + "/tau_res_Nm", rows);
  t.tau_ref_Nm = ReadTrace(r, group + "/tau_ref_Nm", rows);
  return t;
}

void CheckFinite(const Trace& t, const std::string& file, const std::string& path) {
  for (Eigen::Index i = 0; i < t.rows(); ++i)
    for (int j = 0; j < 3; ++j)
      if (!std::isfinite(t(i, j))) {
        std::ostringstream s;
        s << "non-finite value " << t(i, j) << " at row " << i << ", column " << j;
        throw DataError(file, path, s.str());
      }
}

}  // namespace

void RobotTrace::Resize(Eigen::Index n) {
  q_rad.resize(n, 3);
  dq_radps.resize(n, 3);
  tau_res_Nm.resize(n, 3);
  tau_ref_Nm.resize(n, 3);
}

void Demonstration::Resize(Eigen::Index n) {
  t_s.resize(static_cast<size_t>(n));
  primary.Resize(n);
  replica.Resize(n);
  pen_tip_m.resize(n, 3);
  contact_force_N.resize(n, 3);
}

void RobotTrace::KeepFirst(Eigen::Index n) {
  for (Trace* t : {&q_rad, &dq_radps, &tau_res_Nm, &tau_ref_Nm}) t->conservativeResize(n, Eigen::NoChange);
}

void Demonstration::KeepFirst(Eigen::Index n) {
  t_s.resize(static_cast<size_t>(n));
  primary.KeepFirst(n);
  replica.KeepFirst(n);
  pen_tip_m.conservativeResize(n, Eigen::NoChange);
  contact_force_N.conservativeResize(n, Eigen::NoChange);
}

void CheckDemonstration(const Demonstration& d, int64_t rate_hz, const std::string& file,
                        const std::string& g, const std::vector<int>* line_of_row) {
  if (d.t_s.size() < 2)
    throw DataError(file, g + "/t_s", "expected at least 2 samples, got " + std::to_string(d.t_s.size()));
  // Where sample i is: "<group>/t_s" and " at row i" in a recording, "line L, column t_s" in a log.
  auto field = [&](size_t i) {
    return line_of_row ? "line " + std::to_string((*line_of_row)[i]) + ", column t_s" : g + "/t_s";
  };
  auto at = [&](size_t i) { return line_of_row ? std::string() : " at row " + std::to_string(i); };
  const double period = 1.0 / static_cast<double>(rate_hz);
  for (size_t i = 0; i < d.t_s.size(); ++i) {
    if (!std::isfinite(d.t_s[i])) throw DataError(file, field(i), "non-finite time" + at(i));
    if (i == 0) continue;
    const double dt = d.t_s[i] - d.t_s[i - 1];
    if (dt <= 0.0) {
      std::ostringstream s;
      s << "time does not increase" << at(i) << " (" << d.t_s[i - 1] << " s then " << d.t_s[i] << " s)";
      throw DataError(file, field(i), s.str());
    }
    if (std::abs(dt - period) > 0.01 * period) {
      std::ostringstream s;
      s << "sample period " << dt << " s" << at(i) << " does not match rate_hz = " << rate_hz << " ("
        << period << " s)";
      throw DataError(file, field(i), s.str());
    }
  }
  const Eigen::Index n = d.size();
  const std::pair<const Trace*, const char*> traces[] = {
      {&d.primary.q_rad, "/primary/q_rad"},           {&d.primary.dq_radps, "/primary/dq_radps"},
      {&d.primary.tau_res_Nm, "/primary/tau_res_Nm"}, {&d.primary.tau_ref_Nm, "/primary/tau_ref_Nm"},
      {&d.replica.q_rad, "/replica/q_rad"},           {&d.replica.dq_radps, "/replica/dq_radps"},
      {&d.replica.tau_res_Nm, "/replica/tau_res_Nm"}, {&d.replica.tau_ref_Nm, "/replica/tau_ref_Nm"},
      {&d.pen_tip_m, "/replica/pen_tip_m"},           {&d.contact_force_N, "/replica/contact_force_N"}};
  for (const auto& [t, name] : traces) {
    if (t->rows() != n)
      throw DataError(file, g + name,
                      "expected " + std::to_string(n) + " rows, got " + std::to_string(t->rows()));
    CheckFinite(*t, file, g + name);
  }
  if (!(d.commanded_time_s > 0.0) || !std::isfinite(d.commanded_time_s))
    throw DataError(file, g + "/commanded_time_s",
                    "expected a positive completion time, got " + std::to_string(d.commanded_time_s));
}

void WriteRecording(const std::string& path, const Recording& rec) {
  h5::Writer w = h5::Writer::Create(path);
  h5::WriteHeader(w, kRecordingKind, kRecordingSchemaVersion);
  w.SetAttr("/", "rate_hz", rec.rate_hz);
  w.SetAttr("/", "joint_names", std::vector<std::string>(std::begin(kJointNames), std::end(kJointNames)));
  w.SetAttr("/", "source", rec.source);
  w.SetAttr("/", "config", rec.config_json);
  w.SetAttr("/", "inputs", rec.inputs);
  w.Group("/data");
  for (size_t i = 0; i < rec.demos.size(); ++i) {
    const Demonstration& d = rec.demos[i];
    const std::string g = "/data/demo_" + std::to_string(i);
    w.Group(g);
    w.SetAttr(g, "task", d.task);
    w.SetAttr(g, "commanded_time_s", d.commanded_time_s);
    w.SetAttr(g, "measured_time_s", d.measured_time_s);
    w.SetAttr(g, "trial", d.trial);
    w.SetAttr(g, "seed", d.seed);
    w.SetAttr(g, "saturation_ticks", d.saturation_ticks);
    w.SetAttr(g, "contact_lost_ticks", d.contact_lost_ticks);
    w.WriteVector(g + "/t_s", d.t_s);
    w.SetAttr(g + "/t_s", "unit", std::string("s"));
    WriteRobot(w, g + "/primary", d.primary);
    WriteRobot(w, g + "/replica", d.replica);
    WriteTrace(w, g + "/replica/pen_tip_m", d.pen_tip_m, "m");
    WriteTrace(w, g + "/replica/contact_force_N", d.contact_force_N, "N");
  }
  w.Commit();
}

Recording ReadRecording(const std::string& path) {
  const h5::Reader r = h5::Reader::Open(path);
  h5::CheckHeader(r, kRecordingKind, kRecordingSchemaVersion);
  Recording rec;
  rec.rate_hz = r.AttrInt("/", "rate_hz");
  if (rec.rate_hz <= 0)
    throw DataError(path, "/rate_hz", "expected a positive rate, got " + std::to_string(rec.rate_hz));
  rec.source = r.AttrString("/", "source");
  rec.config_json = r.AttrString("/", "config");
  if (r.HasAttr("/", "inputs")) rec.inputs = r.AttrStrings("/", "inputs");
  if (!r.IsGroup("/data")) throw DataError(path, "/data", "no /data group: not a recording");
  for (const std::string& name : r.List("/data")) {
    const std::string g = "/data/" + name;
    Demonstration d;
    d.group = name;
    d.task = r.AttrString(g, "task");
    d.commanded_time_s = r.AttrDouble(g, "commanded_time_s");
    d.measured_time_s = r.AttrDouble(g, "measured_time_s");
    d.trial = r.AttrInt(g, "trial");
    d.seed = r.AttrInt(g, "seed");
    d.saturation_ticks = r.AttrInt(g, "saturation_ticks");
    d.contact_lost_ticks = r.AttrInt(g, "contact_lost_ticks");
    d.t_s = r.ReadVector(g + "/t_s");
    const Eigen::Index n = d.size();
    d.primary = ReadRobot(r, g + "/primary", n);
    d.replica = ReadRobot(r, g + "/replica", n);
    d.pen_tip_m = ReadTrace(r, g + "/replica/pen_tip_m", n);
    d.contact_force_N = ReadTrace(r, g + "/replica/contact_force_N", n);
    CheckDemonstration(d, rec.rate_hz, path, g);
    rec.demos.push_back(std::move(d));
  }
  if (rec.demos.empty()) throw DataError(path, "/data", "the recording holds no demonstrations");
  return rec;
}

}  // namespace tempo::data
