#include "run/sources.h"

#include <algorithm>
#include <cmath>

namespace tempo::run {

ModelSource::ModelSource(const model::ModelArtifact& m, double model_command_s, int task_index, double margin,
                         double ensemble_m)
    : member_out_(static_cast<size_t>(m.spec.fc_outputs())),
      norm_(m.normalisation),
      model_command_s_(model_command_s),
      task_(task_index),
      ensemble_(m.spec.chunk_steps, m.spec.output_features, ensemble_m) {
  if (m.members.empty()) engines_.emplace_back(m);
  for (const model::ModelArtifact& member : m.members) engines_.emplace_back(member);
  lo_ = norm_.lo - margin * (norm_.hi - norm_.lo);
  hi_ = norm_.hi + margin * (norm_.hi - norm_.lo);
}

void ModelSource::Step(const double* response, double, double* out) {
  double* chunk = ensemble_.NextChunk();
  engines_.front().Step(response, model_command_s_, task_, chunk);
  if (engines_.size() > 1) {
    const size_t n = member_out_.size();
    for (size_t e = 1; e < engines_.size(); ++e) {
      engines_[e].Step(response, model_command_s_, task_, member_out_.data());
      for (size_t i = 0; i < n; ++i) chunk[i] += member_out_[i];
    }
    const double members = static_cast<double>(engines_.size());
    for (size_t i = 0; i < n; ++i) chunk[i] /= members;
  }
  std::copy_n(ensemble_.Command(), data::kResponseFeatures, out);
}

bool ModelSource::InRange(const double* out) const {
  for (int f = 0; f < data::kResponseFeatures; ++f) {
    const double n = norm_.Target(f, out[f]);
    if (!(n >= lo_ && n <= hi_)) return false;
  }
  return true;
}

void PlaybackSource::Step(const double*, double t_s, double* out) {
  const double t = d_.t_s.front() + speed_ * t_s;
  const auto n = static_cast<Eigen::Index>(d_.t_s.size());
  const double period = d_.t_s.size() > 1 ? d_.t_s[1] - d_.t_s[0] : 1e-3;
  const double x = std::clamp((t - d_.t_s.front()) / period, 0.0, static_cast<double>(n - 1));
  const auto i = std::min<Eigen::Index>(static_cast<Eigen::Index>(x), n - 2 < 0 ? 0 : n - 2);
  const double w = std::min(1.0, x - static_cast<double>(i));
  const Eigen::Index k = std::min<Eigen::Index>(i + 1, n - 1);
  for (int j = 0; j < 3; ++j) {
    out[j] = (1 - w) * d_.primary.q_rad(i, j) + w * d_.primary.q_rad(k, j);
    out[3 + j] = speed_ * ((1 - w) * d_.primary.dq_radps(i, j) + w * d_.primary.dq_radps(k, j));
    out[6 + j] = (1 - w) * d_.primary.tau_res_Nm(i, j) + w * d_.primary.tau_res_Nm(k, j);
  }
}

void ResponseValues(const control::JointResponse& r, double* out) {
  for (int j = 0; j < 3; ++j) {
    out[j] = r.q[j];
    out[3 + j] = r.dq[j];
    out[6 + j] = r.tau[j];
  }
}

const char* CheckCommand(const CommandSource& source, const double* prediction,
                         const robot::RobotModel& truth, double floor_m, control::JointResponse& command) {
  for (int f = 0; f < data::kResponseFeatures; ++f)
    if (!std::isfinite(prediction[f])) return "non-finite prediction";
  if (!source.InRange(prediction)) return "prediction out of range";
  const Eigen::Vector3d q(prediction[0], prediction[1], prediction[2]);
  if (!truth.WithinLimits(q) || truth.TipPosition(q).z() < floor_m) return "command outside the workspace";
  command.q = q;
  command.dq = Eigen::Vector3d(prediction[3], prediction[4], prediction[5]);
  command.tau = Eigen::Vector3d(prediction[6], prediction[7], prediction[8]);
  return nullptr;
}

}  // namespace tempo::run
