#include "data/dataset.h"

#include <cmath>
#include <sstream>
#include <tuple>

#include "core/error.h"
#include "data/hdf5.h"

namespace tempo::data {

namespace {

std::vector<std::string> MakeNames(const std::string& robot) {
  std::vector<std::string> names;
  for (const char* q : {"q_rad", "dq_radps", "tau_res_Nm"})
    for (int j = 1; j <= 3; ++j) names.push_back(robot + "/" + q + "/" + std::to_string(j));
  return names;
}

FeatureMatrix Rows(const h5::Matrix& m, int64_t offset, int64_t length) {
  FeatureMatrix out(length, m.cols);
  std::copy(m.data.begin() + offset * m.cols, m.data.begin() + (offset + length) * m.cols, out.data());
  return out;
}

void CheckFinite(const h5::Matrix& m, const std::string& file, const std::string& path) {
  for (size_t i = 0; i < m.data.size(); ++i)
    if (!std::isfinite(m.data[i])) {
      std::ostringstream s;
      s << "non-finite value " << m.data[i] << " at row " << i / static_cast<size_t>(m.cols) << ", column "
        << i % static_cast<size_t>(m.cols);
      throw DataError(file, path, s.str());
    }
}

std::vector<double> ReadStat(const h5::Reader& r, const std::string& group, const char* name, size_t n) {
  const std::vector<double> v = r.AttrDoubles(group, name);
  if (v.size() != n)
    throw DataError(
        r.path(), group + "/" + name,
        "expected " + std::to_string(n) + " values (one per feature), got " + std::to_string(v.size()));
  for (double x : v)
    if (!std::isfinite(x)) throw DataError(r.path(), group + "/" + name, "non-finite value");
  return v;
}

}  // namespace

void WriteNormalisation(h5::Writer& w, const std::string& g, const Normalisation& n) {
  w.Group(g);
  w.SetAttr(g, "input_min", n.input_min);
  w.SetAttr(g, "input_max", n.input_max);
  w.SetAttr(g, "target_min", n.target_min);
  w.SetAttr(g, "target_max", n.target_max);
  w.SetAttr(g, "time_min_s", n.time_min_s);
  w.SetAttr(g, "time_max_s", n.time_max_s);
  w.SetAttr(g, "range", std::vector<double>{n.lo, n.hi});
  w.SetAttr(g, "computed_on", std::string("training split"));
}

Normalisation ReadNormalisation(const h5::Reader& r, const std::string& g, size_t inputs, size_t targets) {
  Normalisation n;
  n.input_min = ReadStat(r, g, "input_min", inputs);
  n.input_max = ReadStat(r, g, "input_max", inputs);
  n.target_min = ReadStat(r, g, "target_min", targets);
  n.target_max = ReadStat(r, g, "target_max", targets);
  // min == max is a feature constant on the training data (it maps to the middle); min > max no file that
  // tempo wrote holds.
  for (const auto& [name, min, max] : {std::tuple{"input_max", &n.input_min, &n.input_max},
                                       std::tuple{"target_max", &n.target_min, &n.target_max}})
    for (size_t f = 0; f < min->size(); ++f)
      if ((*min)[f] > (*max)[f])
        throw DataError(r.path(), g + "/" + name,
                        "feature " + std::to_string(f) + ": maximum " + std::to_string((*max)[f]) +
                            " below its minimum " + std::to_string((*min)[f]));
  n.time_min_s = r.AttrDouble(g, "time_min_s");
  n.time_max_s = r.AttrDouble(g, "time_max_s");
  if (!std::isfinite(n.time_min_s) || !std::isfinite(n.time_max_s) || n.time_max_s < n.time_min_s)
    throw DataError(r.path(), g + "/time_max_s", "expected finite time_min_s <= time_max_s");
  const std::vector<double> range = ReadStat(r, g, "range", 2);
  n.lo = range[0];
  n.hi = range[1];
  if (!(n.hi > n.lo)) throw DataError(r.path(), g + "/range", "expected [lo, hi] with lo < hi");
  return n;
}

const std::vector<std::string>& ResponseFeatureNames(const std::string& robot) {
  static const std::vector<std::string> replica = MakeNames("replica"), primary = MakeNames("primary");
  return robot == "primary" ? primary : replica;
}

double Normalisation::Apply(double v, double min, double max, double lo, double hi) {
  if (!(max > min)) return 0.5 * (lo + hi);
  return lo + (hi - lo) * (v - min) / (max - min);
}

double Normalisation::Invert(double n, double min, double max, double lo, double hi) {
  if (!(max > min)) return min;
  return min + (max - min) * (n - lo) / (hi - lo);
}

size_t Dataset::CountSplit(bool validation) const {
  size_t n = 0;
  for (const Sequence& s : sequences) n += s.validation == validation;
  return n;
}

void WriteDataset(const std::string& path, const Dataset& d) {
  h5::Writer w = h5::Writer::Create(path);
  h5::WriteHeader(w, kDatasetKind, kDatasetSchemaVersion);
  w.SetAttr("/", "config", d.config_json);
  w.SetAttr("/", "inputs", d.inputs);
  w.SetAttr("/", "control_hz", d.rates.control_hz);
  w.SetAttr("/", "model_hz", d.rates.model_hz);
  w.SetAttr("/", "lookahead_steps", d.rates.lookahead_steps);
  w.SetAttr("/", "rate_reference_s", d.rates.rate_reference_s);
  w.SetAttr("/", "input_names", d.input_names);
  w.SetAttr("/", "target_names", d.target_names);
  w.SetAttr("/", "tasks", d.tasks);

  const int64_t features = static_cast<int64_t>(d.input_names.size());
  int64_t rows = 0;
  for (const Sequence& s : d.sequences) rows += s.length();
  std::vector<double> inputs, targets;
  inputs.reserve(static_cast<size_t>(rows * features));
  targets.reserve(static_cast<size_t>(rows * features));
  std::vector<std::string> demo_names;
  std::vector<int64_t> demo_index, task_index, phase, start, validation, offset, length;
  std::vector<double> time_command;
  int64_t row = 0;
  for (const Sequence& s : d.sequences) {
    inputs.insert(inputs.end(), s.inputs.data(), s.inputs.data() + s.inputs.size());
    targets.insert(targets.end(), s.targets.data(), s.targets.data() + s.targets.size());
    demo_names.push_back(s.demo);
    demo_index.push_back(s.demo_index);
    task_index.push_back(s.task_index);
    time_command.push_back(s.time_command_s);
    phase.push_back(s.phase_ticks);
    start.push_back(s.start_tick);
    validation.push_back(s.validation ? 1 : 0);
    offset.push_back(row);
    length.push_back(s.length());
    row += s.length();
  }
  w.Group("/sequences");
  w.WriteMatrix("/sequences/inputs", inputs.data(), rows, features);
  w.SetAttr("/sequences/inputs", "names", d.input_names);
  w.WriteMatrix("/sequences/targets", targets.data(), rows, features);
  w.SetAttr("/sequences/targets", "names", d.target_names);
  w.WriteStrings("/sequences/demo_names", demo_names);
  w.WriteInts("/sequences/demo_index", demo_index);
  w.WriteInts("/sequences/task_index", task_index);
  w.WriteVector("/sequences/time_command_s", time_command);
  w.WriteInts("/sequences/phase_ticks", phase);
  w.WriteInts("/sequences/start_tick", start);
  w.WriteInts("/sequences/validation", validation);
  w.WriteInts("/sequences/offset", offset);
  w.WriteInts("/sequences/length", length);

  WriteNormalisation(w, "/normalisation", d.normalisation);
  w.Commit();
}

// Long but linear: the file's fields one after another, each checked where it is read, so that an error
// names the field it is in.
Dataset ReadDataset(const std::string& path) {
  const h5::Reader r = h5::Reader::Open(path);
  h5::CheckHeader(r, kDatasetKind, kDatasetSchemaVersion);
  Dataset d;
  d.config_json = r.AttrString("/", "config");
  if (r.HasAttr("/", "inputs")) d.inputs = r.AttrStrings("/", "inputs");
  d.rates.control_hz = r.AttrInt32("/", "control_hz");
  d.rates.model_hz = r.AttrInt32("/", "model_hz");
  d.rates.lookahead_steps = r.AttrInt32("/", "lookahead_steps");
  // Files from before scaled rates are of the fixed rate.
  if (r.HasAttr("/", "rate_reference_s")) d.rates.rate_reference_s = r.AttrDouble("/", "rate_reference_s");
  if (!std::isfinite(d.rates.rate_reference_s) || d.rates.rate_reference_s < 0.0)
    throw DataError(path, "/rate_reference_s",
                    "expected a reference time >= 0 s (0 = the fixed rate), got " +
                        std::to_string(d.rates.rate_reference_s));
  if (d.rates.ticks_per_step() <= 0 || d.rates.lookahead_steps < 1)
    throw DataError(path, "/model_hz",
                    "control_hz " + std::to_string(d.rates.control_hz) + ", model_hz " +
                        std::to_string(d.rates.model_hz) + " and lookahead_steps " +
                        std::to_string(d.rates.lookahead_steps) + " do not fit together");
  d.input_names = r.AttrStrings("/", "input_names");
  d.target_names = r.AttrStrings("/", "target_names");
  d.tasks = r.AttrStrings("/", "tasks");
  if (d.input_names.empty() || d.target_names.empty() || d.tasks.empty())
    throw DataError(path, "/input_names", "empty feature or task names");

  const auto features = static_cast<int64_t>(d.input_names.size());
  const h5::Matrix inputs = r.ReadMatrix("/sequences/inputs", features);
  const h5::Matrix targets = r.ReadMatrix("/sequences/targets", static_cast<int64_t>(d.target_names.size()));
  if (targets.rows != inputs.rows)
    throw DataError(
        path, "/sequences/targets",
        "expected " + std::to_string(inputs.rows) + " rows (as inputs), got " + std::to_string(targets.rows));
  CheckFinite(inputs, path, "/sequences/inputs");
  CheckFinite(targets, path, "/sequences/targets");
  const std::vector<std::string> demo_names = r.ReadStrings("/sequences/demo_names");
  const std::vector<int64_t> demo_index = r.ReadInts("/sequences/demo_index"),
                             task_index = r.ReadInts("/sequences/task_index"),
                             phase = r.ReadInts("/sequences/phase_ticks"),
                             start = r.ReadInts("/sequences/start_tick"),
                             validation = r.ReadInts("/sequences/validation"),
                             offset = r.ReadInts("/sequences/offset"),
                             length = r.ReadInts("/sequences/length");
  const std::vector<double> time_command = r.ReadVector("/sequences/time_command_s");
  const size_t count = demo_names.size();
  const std::pair<size_t, const char*> sizes[] = {
      {demo_index.size(), "demo_index"}, {task_index.size(), "task_index"},
      {phase.size(), "phase_ticks"},     {start.size(), "start_tick"},
      {validation.size(), "validation"}, {offset.size(), "offset"},
      {length.size(), "length"},         {time_command.size(), "time_command_s"}};
  for (const auto& [n, name] : sizes)
    if (n != count)
      throw DataError(
          path, std::string("/sequences/") + name,
          "expected " + std::to_string(count) + " values (one per sequence), got " + std::to_string(n));
  if (count == 0) throw DataError(path, "/sequences", "the dataset holds no sequences");
  for (size_t i = 0; i < count; ++i) {
    if (offset[i] < 0 || length[i] < 1 || offset[i] + length[i] > inputs.rows)
      throw DataError(path, "/sequences/length",
                      "sequence " + std::to_string(i) + " (rows " + std::to_string(offset[i]) + " + " +
                          std::to_string(length[i]) + ") lies outside the " + std::to_string(inputs.rows) +
                          " rows");
    if (task_index[i] < 0 || task_index[i] >= static_cast<int64_t>(d.tasks.size()))
      throw DataError(path, "/sequences/task_index",
                      "sequence " + std::to_string(i) + ": task index " + std::to_string(task_index[i]) +
                          " outside the tasks");
    if (!(time_command[i] > 0.0) || !std::isfinite(time_command[i]))
      throw DataError(path, "/sequences/time_command_s",
                      "sequence " + std::to_string(i) + ": expected a positive time");
    Sequence s;
    s.demo = demo_names[i];
    s.demo_index = demo_index[i];
    s.task_index = static_cast<int>(task_index[i]);
    s.time_command_s = time_command[i];
    s.phase_ticks = phase[i];
    s.start_tick = start[i];
    s.validation = validation[i] != 0;
    s.inputs = Rows(inputs, offset[i], length[i]);
    s.targets = Rows(targets, offset[i], length[i]);
    d.sequences.push_back(std::move(s));
  }

  d.normalisation = ReadNormalisation(r, "/normalisation", d.input_names.size(), d.target_names.size());
  return d;
}

}  // namespace tempo::data
