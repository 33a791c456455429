#include "model/artifact.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/json_reader.h"
#include "data/hdf5.h"

namespace tempo::model {

namespace {

std::string PathOf(const std::string& name) {
  const size_t dot = name.find('.');
  return "/weights/" + name.substr(0, dot) + "/" + name.substr(dot + 1);
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return "[" + s + "]";
}

}  // namespace

std::vector<std::pair<std::string, std::vector<int64_t>>> ExpectedWeights(const ModelSpec& s) {
  std::vector<std::pair<std::string, std::vector<int64_t>>> w;
  const int64_t gates = 4 * static_cast<int64_t>(s.hidden);
  auto stack = [&](const std::string& name, int first_layer, int count) {
    for (int l = 0; l < count; ++l) {
      const std::string k = std::to_string(l);
      w.push_back({name + ".weight_ih_l" + k, {gates, s.layer_input_size(first_layer + l)}});
      w.push_back({name + ".weight_hh_l" + k, {gates, s.hidden}});
      w.push_back({name + ".bias_ih_l" + k, {gates}});
      w.push_back({name + ".bias_hh_l" + k, {gates}});
    }
  };
  stack("lstm", 0, s.lower_layers());
  if (s.split()) stack("lstm_last", s.layers - 1, 1);
  w.push_back({"fc.weight", {s.fc_outputs(), s.hidden}});
  w.push_back({"fc.bias", {s.fc_outputs()}});
  return w;
}

void WriteModel(const std::string& path, const ModelArtifact& m) {
  h5::Writer w = h5::Writer::Create(path);
  h5::WriteHeader(w, kModelKind, kModelSchemaVersion);
  w.SetAttr("/", "variant", VariantName(m.spec.variant));
  w.SetAttr("/", "layers", m.spec.layers);
  w.SetAttr("/", "hidden", m.spec.hidden);
  w.SetAttr("/", "response_features", m.spec.response_features);
  w.SetAttr("/", "output_features", m.spec.output_features);
  w.SetAttr("/", "chunk_steps", m.spec.chunk_steps);
  w.SetAttr("/", "phase_input", m.spec.phase_input ? 1 : 0);
  w.SetAttr("/", "input_names", m.input_names);
  w.SetAttr("/", "target_names", m.target_names);
  w.SetAttr("/", "tasks", m.tasks);
  w.SetAttr("/", "control_hz", m.rates.control_hz);
  w.SetAttr("/", "model_hz", m.rates.model_hz);
  w.SetAttr("/", "lookahead_steps", m.rates.lookahead_steps);
  w.SetAttr("/", "rate_reference_s", m.rates.rate_reference_s);
  w.SetAttr("/", "dataset", m.dataset);
  w.SetAttr("/", "dataset_sha256", m.dataset_sha256);
  w.SetAttr("/", "config", m.config_json);
  w.SetAttr("/", "training", m.training_json);
  w.SetAttr("/", "trained_times", nlohmann::json(m.trained_times).dump());
  for (const auto& [name, shape] : ExpectedWeights(m.spec)) {
    const auto it = m.weights.find(name);
    assert(it != m.weights.end() && it->second.shape == shape);
    const std::vector<double> values(it->second.data.begin(), it->second.data.end());
    if (shape.size() == 2) {
      w.WriteMatrix(PathOf(name), values.data(), shape[0], shape[1]);
    } else {
      w.WriteVector(PathOf(name), values);
    }
  }
  data::WriteNormalisation(w, "/normalisation", m.normalisation);
  w.Commit();
}

namespace {

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// Long but linear: the file's fields one after another, each checked where it is read, so that an error
// names the field it is in.
ModelArtifact ReadModelFile(const std::string& path) {
  const h5::Reader r = h5::Reader::Open(path);
  h5::CheckHeader(r, kModelKind, kModelSchemaVersion);
  ModelArtifact m;
  const std::string variant = r.AttrString("/", "variant");
  const auto v = ParseVariant(variant);
  if (!v)
    throw DataError(path, "/variant",
                    "unknown variant '" + variant + "' (expected SI-TI, SL-TL, SI-TL or SL-TI)");
  m.spec.variant = *v;
  m.spec.layers = r.AttrInt32("/", "layers");
  m.spec.hidden = r.AttrInt32("/", "hidden");
  m.spec.response_features = r.AttrInt32("/", "response_features");
  m.spec.output_features = r.AttrInt32("/", "output_features");
  // Models from before action chunks predict one step.
  if (r.HasAttr("/", "chunk_steps")) m.spec.chunk_steps = r.AttrInt32("/", "chunk_steps");
  if (r.HasAttr("/", "phase_input")) m.spec.phase_input = r.AttrInt32("/", "phase_input") != 0;
  m.input_names = r.AttrStrings("/", "input_names");
  m.target_names = r.AttrStrings("/", "target_names");
  m.tasks = r.AttrStrings("/", "tasks");
  m.spec.tasks = static_cast<int>(m.tasks.size());
  if (const std::string problem = m.spec.Problem(); !problem.empty())
    throw DataError(path, "/layers", problem);
  if (static_cast<int>(m.input_names.size()) != m.spec.response_features)
    throw DataError(path, "/input_names",
                    "expected " + std::to_string(m.spec.response_features) + " names, got " +
                        std::to_string(m.input_names.size()));
  if (static_cast<int>(m.target_names.size()) != m.spec.output_features)
    throw DataError(path, "/target_names",
                    "expected " + std::to_string(m.spec.output_features) + " names, got " +
                        std::to_string(m.target_names.size()));
  m.rates.control_hz = r.AttrInt32("/", "control_hz");
  m.rates.model_hz = r.AttrInt32("/", "model_hz");
  m.rates.lookahead_steps = r.AttrInt32("/", "lookahead_steps");
  // Files from before scaled rates are of the fixed rate.
  if (r.HasAttr("/", "rate_reference_s")) m.rates.rate_reference_s = r.AttrDouble("/", "rate_reference_s");
  if (!std::isfinite(m.rates.rate_reference_s) || m.rates.rate_reference_s < 0.0)
    throw DataError(path, "/rate_reference_s",
                    "expected a reference time >= 0 s (0 = the fixed rate), got " +
                        std::to_string(m.rates.rate_reference_s));
  if (m.rates.ticks_per_step() <= 0 || m.rates.lookahead_steps < 1)
    throw DataError(path, "/model_hz",
                    "control_hz " + std::to_string(m.rates.control_hz) + " and model_hz " +
                        std::to_string(m.rates.model_hz) + " do not fit together");
  m.dataset = r.AttrString("/", "dataset");
  m.dataset_sha256 = r.AttrString("/", "dataset_sha256");
  m.config_json = r.AttrString("/", "config");
  m.training_json = r.AttrString("/", "training");
  if (r.HasAttr("/", "trained_times")) {
    try {
      m.trained_times = nlohmann::json::parse(r.AttrString("/", "trained_times"))
                            .get<std::map<std::string, std::vector<double>>>();
    } catch (const nlohmann::json::exception& e) {
      throw DataError(path, "/trained_times",
                      std::string("expected {task: [times]} as JSON text: ") + e.what());
    }
  }
  for (const auto& [name, shape] : ExpectedWeights(m.spec)) {
    const std::string p = PathOf(name);
    if (!r.Exists(p))
      throw DataError(
          path, p,
          "missing weight for variant " + variant + " with " + std::to_string(m.spec.layers) + " layers");
    const std::vector<int64_t> found = r.Shape(p);
    if (found != shape) {
      auto text = [](const std::vector<int64_t>& dims) {
        std::string t;
        for (auto x : dims) t += (t.empty() ? "" : ", ") + std::to_string(x);
        return "[" + t + "]";
      };
      throw DataError(path, p, "expected shape " + text(shape) + ", got " + text(found));
    }
    Tensor t;
    t.shape = shape;
    if (shape.size() == 2) {
      const h5::Matrix mat = r.ReadMatrix(p, shape[1]);
      t.data.assign(mat.data.begin(), mat.data.end());
    } else {
      const std::vector<double> vec = r.ReadVector(p, shape[0]);
      t.data.assign(vec.begin(), vec.end());
    }
    for (size_t i = 0; i < t.data.size(); ++i)
      if (!std::isfinite(t.data[i]))
        throw DataError(path, p, "non-finite weight at element " + std::to_string(i));
    m.weights[name] = std::move(t);
  }
  m.normalisation = data::ReadNormalisation(r, "/normalisation", m.input_names.size(), m.target_names.size());
  return m;
}

// What every member of an ensemble must share with the first so that their mean is one command of one
// loop: "" when it does, else what differs.
std::string Mismatch(const ModelArtifact& a, const ModelArtifact& b) {
  if (a.spec.variant != b.spec.variant) return "variant " + VariantName(b.spec.variant);
  if (a.spec.chunk_steps != b.spec.chunk_steps) return "chunk_steps " + std::to_string(b.spec.chunk_steps);
  if (a.input_names != b.input_names) return "input_names " + Join(b.input_names);
  if (a.target_names != b.target_names) return "target_names " + Join(b.target_names);
  if (a.tasks != b.tasks) return "tasks " + Join(b.tasks);
  if (a.rates.control_hz != b.rates.control_hz || a.rates.model_hz != b.rates.model_hz ||
      a.rates.lookahead_steps != b.rates.lookahead_steps ||
      a.rates.rate_reference_s != b.rates.rate_reference_s)
    return "rates (model_hz " + std::to_string(b.rates.model_hz) + ", rate_reference_s " +
           std::to_string(b.rates.rate_reference_s) + ")";
  const data::Normalisation &n = a.normalisation, &m = b.normalisation;
  if (n.input_min != m.input_min || n.input_max != m.input_max || n.target_min != m.target_min ||
      n.target_max != m.target_max || n.time_min_s != m.time_min_s || n.time_max_s != m.time_max_s ||
      n.lo != m.lo || n.hi != m.hi)
    return "normalisation (members must be models of one dataset)";
  if (a.trained_times != b.trained_times) return "trained_times";
  return "";
}

// A manifest's "time_map": {"source": "...", "tasks": {"A": {"command_s": [...], "model_s": [...]}, ...}};
// an absent one reads as no map.
std::map<std::string, TimeMap> ReadTimeMaps(JsonReader r, std::string& source) {
  std::map<std::string, TimeMap> maps;
  if (!r.Has("tasks")) {
    r.Read("source", source, Need::kOptional);
    r.Finish();
    return maps;
  }
  r.Read("source", source, Need::kRequired);
  const nlohmann::json* tasks = r.Raw("tasks", Need::kRequired);
  r.Finish();
  const std::string where = r.path() + "/tasks";
  if (!tasks->is_object() || tasks->empty())
    throw ConfigError(r.file(), where, "expected an object of tasks' maps, got " + Excerpt(*tasks));
  for (const auto& [task, value] : tasks->items()) {
    if (!value.is_object())
      throw ConfigError(r.file(), where + "/" + task,
                        "expected {\"command_s\": [...], \"model_s\": [...]}, got " + Excerpt(value));
    JsonReader t(value, r.file(), where + "/" + task);
    TimeMap m;
    t.Read("command_s", m.command_s, Need::kRequired, Range{0.0, 3600.0, true}, 2);
    t.Read("model_s", m.model_s, Need::kRequired, Range{0.0, 3600.0, true}, 2);
    t.Finish();
    if (m.model_s.size() != m.command_s.size())
      t.Fail("model_s", std::to_string(m.model_s.size()) + " knots where command_s has " +
                            std::to_string(m.command_s.size()));
    for (const auto& [key, v] : {std::pair{"command_s", &m.command_s}, std::pair{"model_s", &m.model_s}})
      for (size_t i = 1; i < v->size(); ++i)
        if (!((*v)[i] > (*v)[i - 1]))
          t.Fail(key,
                 "knots must increase strictly, got " + Excerpt((*v)[i]) + " after " + Excerpt((*v)[i - 1]));
    maps[task] = std::move(m);
  }
  return maps;
}

ModelArtifact ReadEnsemble(const std::string& path) {
  const nlohmann::json root = JsonReader::ParseFile(path);
  JsonReader r(root, path);
  std::string kind;
  r.ReadChoice("tempo_kind", kind, Need::kRequired, {"ensemble"});
  const nlohmann::json* list = r.Raw("members", Need::kRequired);
  std::string time_map_source;
  const std::map<std::string, TimeMap> time_maps =
      ReadTimeMaps(r.Object("time_map", Need::kOptional), time_map_source);
  r.Finish();
  if (!list->is_array() || list->empty())
    throw ConfigError(path, "/members",
                      "expected an array of at least one model file, got " + Excerpt(*list));
  const size_t slash = path.rfind('/');
  const std::string folder = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  std::vector<ModelArtifact> members;
  std::vector<std::string> files;
  for (size_t i = 0; i < list->size(); ++i) {
    const nlohmann::json& item = (*list)[i];
    const std::string where = "/members/" + std::to_string(i);
    if (!item.is_string() || item.get<std::string>().empty())
      throw ConfigError(path, where, "expected a model file's path, got " + Excerpt(item));
    const std::string name = item.get<std::string>();
    if (EndsWith(name, ".json")) throw ConfigError(path, where, "'" + name + "': an ensemble of ensembles");
    const std::string file = !name.empty() && name[0] == '/' ? name : folder + name;
    members.push_back(ReadModelFile(file));
    files.push_back(file);
    if (i > 0)
      if (const std::string what = Mismatch(members.front(), members.back()); !what.empty())
        throw ConfigError(path, where, "'" + name + "' differs from the first member in its " + what);
  }
  // The ensemble's own fields are the first member's but its weights, which only the members hold.
  ModelArtifact first = members.front();
  first.weights.clear();
  first.members = std::move(members);
  first.member_files = std::move(files);
  for (const auto& [task, map] : time_maps)
    if (std::find(first.tasks.begin(), first.tasks.end(), task) == first.tasks.end())
      throw ConfigError(
          path, "/time_map/tasks/" + task,
          "the members were not trained for task '" + task + "' (tasks " + Join(first.tasks) + ")");
  first.time_maps = time_maps;
  first.time_map_source = time_map_source;
  return first;
}

}  // namespace

double ModelCommand(const ModelArtifact& m, const std::string& task, double T) {
  const auto found = m.time_maps.find(task);
  if (found == m.time_maps.end()) return T;
  const std::vector<double>&c = found->second.command_s, &s = found->second.model_s;
  if (T <= c.front()) return s.front();
  if (T >= c.back()) return s.back();
  const size_t i = static_cast<size_t>(std::upper_bound(c.begin(), c.end(), T) - c.begin());
  const double w = (T - c[i - 1]) / (c[i] - c[i - 1]);
  return s[i - 1] + w * (s[i] - s[i - 1]);
}

ModelArtifact ReadModel(const std::string& path) {
  return EndsWith(path, ".json") ? ReadEnsemble(path) : ReadModelFile(path);
}

void CheckModelFitsDataset(const ModelArtifact& m, const std::string& model_file, const data::Dataset& d,
                           const std::string& dataset_file) {
  const std::string where = " (dataset " + dataset_file + ")";
  if (m.input_names != d.input_names)
    throw DataError(model_file, "/input_names",
                    "feature order " + Join(m.input_names) + " does not match the dataset's " +
                        Join(d.input_names) + where);
  if (m.target_names != d.target_names)
    throw DataError(model_file, "/target_names",
                    "target order " + Join(m.target_names) + " does not match the dataset's " +
                        Join(d.target_names) + where);
  if (m.tasks != d.tasks)
    throw DataError(model_file, "/tasks",
                    "tasks " + Join(m.tasks) + " do not match the dataset's " + Join(d.tasks) + where);
  if (m.rates.model_hz != d.rates.model_hz || m.rates.lookahead_steps != d.rates.lookahead_steps)
    throw DataError(model_file, "/model_hz",
                    "model at " + std::to_string(m.rates.model_hz) + " Hz with look-ahead " +
                        std::to_string(m.rates.lookahead_steps) + ", dataset at " +
                        std::to_string(d.rates.model_hz) + " Hz with " +
                        std::to_string(d.rates.lookahead_steps) + where);
  if (m.rates.rate_reference_s != d.rates.rate_reference_s)
    throw DataError(model_file, "/rate_reference_s",
                    "model rate scaled to " + std::to_string(m.rates.rate_reference_s) +
                        " s, the dataset's to " + std::to_string(d.rates.rate_reference_s) +
                        " s (0 = fixed)" + where);
}

std::vector<std::pair<std::string, std::string>> MemberInputs(const ModelArtifact& model,
                                                              const std::string& option) {
  std::vector<std::pair<std::string, std::string>> inputs;
  for (const std::string& member : model.member_files) inputs.push_back({option, member});
  return inputs;
}

}  // namespace tempo::model
