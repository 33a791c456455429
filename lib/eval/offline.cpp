#include "eval/offline.h"

#include <cmath>

#include "core/error.h"
#include "data/hdf5.h"
#include "model/engine.h"

namespace tempo::eval {

OfflineResult PredictOffline(const model::ModelArtifact& m, const std::string& model_file,
                             const data::Dataset& d, const std::string& dataset_file) {
  model::CheckModelFitsDataset(m, model_file, d, dataset_file);
  OfflineResult r;
  model::LstmEngine engine(m);
  const auto F = static_cast<size_t>(m.spec.output_features);
  // An action chunk's first step is the prediction of the target; the later ones are not compared.
  std::vector<double> chunk(static_cast<size_t>(m.spec.fc_outputs()));
  std::vector<double> sq(F, 0.0);
  double norm_sq = 0.0, copy_sq = 0.0;
  int64_t rows = 0;
  // The copy predictor needs inputs and targets that are the two robots' responses, in the same order.
  const bool response = d.input_names == data::ResponseFeatureNames("replica") &&
                        d.target_names == data::ResponseFeatureNames("primary");
  constexpr int kJoints = 3;
  std::vector<double> lead_sum(kJoints, 0.0), lead_sq(kJoints, 0.0);  // the residual is sq's (units)
  for (const data::Sequence& s : d.sequences) {
    if (!s.validation) continue;
    engine.Reset();
    data::FeatureMatrix p(s.length(), static_cast<Eigen::Index>(F));
    for (Eigen::Index k = 0; k < s.length(); ++k) {
      engine.Step(s.inputs.row(k).data(), s.time_command_s, s.task_index, chunk.data());
      for (size_t f = 0; f < F; ++f) p(k, static_cast<Eigen::Index>(f)) = chunk[f];
      for (size_t f = 0; f < F; ++f) {
        const auto c = static_cast<Eigen::Index>(f);
        const double e = p(k, c) - s.targets(k, c);
        sq[f] += e * e;
        const double en = m.normalisation.Target(static_cast<int>(f), p(k, c)) -
                          m.normalisation.Target(static_cast<int>(f), s.targets(k, c));
        norm_sq += en * en;
        if (response) {
          // Angles and velocities copied, torques mirrored (the bilateral law's tau_p = -tau_r).
          const double copy = (f < 2 * kJoints ? 1.0 : -1.0) * s.inputs(k, c);
          const double ec = m.normalisation.Target(static_cast<int>(f), copy) -
                            m.normalisation.Target(static_cast<int>(f), s.targets(k, c));
          copy_sq += ec * ec;
        }
      }
      if (response)
        for (int j = 0; j < kJoints; ++j) {
          const double lead = s.targets(k, j) - s.inputs(k, j);
          lead_sum[j] += lead;
          lead_sq[j] += lead * lead;
        }
    }
    rows += s.length();
    r.sequences.push_back(&s);
    r.predictions.push_back(std::move(p));
  }
  if (rows == 0) throw DataError(dataset_file, "/sequences/validation", "no validation sequence to predict");
  for (double v : sq) r.rmse.push_back(std::sqrt(v / static_cast<double>(rows)));
  const auto N = static_cast<double>(rows);
  r.normalised_mse = norm_sq / (N * static_cast<double>(F));
  r.copy_normalised_mse = response ? copy_sq / (N * static_cast<double>(F)) : std::nan("");
  for (int j = 0; j < kJoints; ++j) {
    const double total = lead_sq[j] - lead_sum[j] * lead_sum[j] / N;
    r.lead_r2.push_back(response && total > 0.0 ? 1.0 - sq[static_cast<size_t>(j)] / total : std::nan(""));
  }
  return r;
}

void WritePredictions(const std::string& path, const OfflineResult& r, const data::Dataset& d,
                      const nlohmann::json& provenance) {
  h5::Writer w = h5::Writer::Create(path);
  h5::WriteHeader(w, "predictions", 1);
  for (const auto& [key, value] : provenance.items())
    w.SetAttr("/", key, value.is_string() ? value.get<std::string>() : value.dump());
  w.SetAttr("/", "target_names", d.target_names);
  const int64_t F = static_cast<int64_t>(d.target_names.size());
  std::vector<double> pred, target, time;
  std::vector<std::string> demos;
  std::vector<int64_t> task, phase, offset, length;
  int64_t row = 0;
  for (size_t i = 0; i < r.sequences.size(); ++i) {
    const data::Sequence& s = *r.sequences[i];
    pred.insert(pred.end(), r.predictions[i].data(), r.predictions[i].data() + r.predictions[i].size());
    target.insert(target.end(), s.targets.data(), s.targets.data() + s.targets.size());
    demos.push_back(s.demo);
    task.push_back(s.task_index);
    time.push_back(s.time_command_s);
    phase.push_back(s.phase_ticks);
    offset.push_back(row);
    length.push_back(s.length());
    row += s.length();
  }
  w.Group("/sequences");
  w.WriteMatrix("/sequences/predictions", pred.data(), row, F);
  w.WriteMatrix("/sequences/targets", target.data(), row, F);
  w.WriteStrings("/sequences/demo_names", demos);
  w.WriteInts("/sequences/task_index", task);
  w.WriteVector("/sequences/time_command_s", time);
  w.WriteInts("/sequences/phase_ticks", phase);
  w.WriteInts("/sequences/offset", offset);
  w.WriteInts("/sequences/length", length);
  w.Group("/rmse");
  w.SetAttr("/rmse", "per_feature", r.rmse);
  w.SetAttr("/rmse", "q_rad", std::vector<double>(r.rmse.begin(), r.rmse.begin() + 3));
  w.SetAttr("/rmse", "dq_radps", std::vector<double>(r.rmse.begin() + 3, r.rmse.begin() + 6));
  w.SetAttr("/rmse", "tau_res_Nm", std::vector<double>(r.rmse.begin() + 6, r.rmse.begin() + 9));
  w.SetAttr("/rmse", "normalised_mse", r.normalised_mse);
  w.SetAttr("/rmse", "copy_normalised_mse", r.copy_normalised_mse);
  w.SetAttr("/rmse", "lead_r2", r.lead_r2);
  w.Commit();
}

namespace {

nlohmann::json Finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
nlohmann::json FiniteAll(const std::vector<double>& v) {
  nlohmann::json j = nlohmann::json::array();
  for (double x : v) j.push_back(Finite(x));
  return j;
}

}  // namespace

nlohmann::json OfflineSummary(const OfflineResult& r, const data::Dataset&) {
  int64_t steps = 0;
  for (const auto* s : r.sequences) steps += s->length();
  return {{"validation_sequences", r.sequences.size()},
          {"steps", steps},
          {"rmse",
           {{"q_rad", std::vector<double>(r.rmse.begin(), r.rmse.begin() + 3)},
            {"dq_radps", std::vector<double>(r.rmse.begin() + 3, r.rmse.begin() + 6)},
            {"tau_res_Nm", std::vector<double>(r.rmse.begin() + 6, r.rmse.begin() + 9)}}},
          {"normalised_mse", r.normalised_mse},
          {"copy_predictor", {{"normalised_mse", Finite(r.copy_normalised_mse)}}},
          {"lead_r2", {{"q", FiniteAll(r.lead_r2)}}}};
}

}  // namespace tempo::eval
