#include "sim/pair_log.h"

namespace tempo::sim {

namespace {
void LogArm(const ArmSample& a, Eigen::Index row, data::RobotTrace& t) {
  t.q_rad.row(row) = a.response.q.transpose();
  t.dq_radps.row(row) = a.response.dq.transpose();
  t.tau_res_Nm.row(row) = a.response.tau.transpose();
  t.tau_ref_Nm.row(row) = a.tau_ref.transpose();
}
}  // namespace

void LogPairSample(const PairSample& s, Eigen::Index row, data::Demonstration& d) {
  d.t_s[static_cast<size_t>(row)] = s.t_s;
  LogArm(s.primary, row, d.primary);
  LogArm(s.replica, row, d.replica);
  d.pen_tip_m.row(row) = s.replica.tip_m.transpose();
  d.contact_force_N.row(row) = s.replica.contact_force_N.transpose();
  d.saturation_ticks += (s.primary.saturated_joints + s.replica.saturated_joints) > 0;
}

data::Demonstration DemonstrationFromSamples(const std::vector<PairSample>& samples) {
  data::Demonstration d;
  d.Resize(static_cast<Eigen::Index>(samples.size()));
  for (size_t i = 0; i < samples.size(); ++i) LogPairSample(samples[i], static_cast<Eigen::Index>(i), d);
  return d;
}

}  // namespace tempo::sim
