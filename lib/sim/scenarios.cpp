#include "sim/scenarios.h"

#include <cmath>
#include <sstream>
#include <string>

#include "core/error.h"

namespace tempo::sim {

namespace {
constexpr double kFreeStart = 0.5, kFreeEnd = 1.5;    // lateral move in the air
constexpr double kPressStart = 2.5, kPressEnd = 4.5;  // stroke on the paper
const Vec3 kStartPose(0.0, 0.35, 0.75);
}  // namespace

WaypointPath PressAndStrokePath(const robot::RobotModel& model, const Vec3& q_start, double paper_height_m,
                                double press_depth_m) {
  const Vec3 p0 = model.TipPosition(q_start);
  const Vec3 side = p0 + Vec3(0.0, 0.02, 0.0);
  const Vec3 down(side.x(), side.y(), paper_height_m - press_depth_m);
  const Vec3 stroke_end = down + Vec3(0.025, -0.02, 0.0);
  const Vec3 up(stroke_end.x(), stroke_end.y(), p0.z());
  return WaypointPath({{0.0, p0},
                       {kFreeStart, p0},
                       {kFreeEnd, side},
                       {2.0, down},
                       {kPressStart, down},
                       {4.0, stroke_end},
                       {kPressEnd, stroke_end},
                       {5.0, up},
                       {5.5, up}});
}

BilateralMetrics RunPressAndStroke(const robot::RobotModel& truth, const SimConfig& config,
                                   const HandImpedance& hand_impedance, std::vector<PairSample>* samples) {
  BilateralPair pair(truth, config);
  pair.Reset(kStartPose, kStartPose);
  const WaypointPath path = PressAndStrokePath(truth, kStartPose, config.paper.height_m);
  ImpedanceHand<const WaypointPath&> hand(path, hand_impedance.stiffness_Npm, hand_impedance.damping_Nspm);
  const int64_t ticks = config.rates.SecondsToTicks(path.duration_s());
  if (samples) samples->reserve(static_cast<size_t>(ticks));

  BilateralMetrics m;
  double sum_e_free = 0, sum_e_contact = 0, sum_f_free = 0, sum_f_contact = 0, sum_r_contact = 0, sum_fn = 0;
  double sxy = 0, sxx = 0, syy = 0, sx = 0, sy = 0;
  int pressed = 0, pressed_in_contact = 0, n_mirror = 0;
  for (int64_t k = 0; k < ticks; ++k) {
    const PairSample& s = pair.Tick(&hand);
    // A hand too stiff or too damped for the 1 ms step makes the pair unstable: stop there rather than
    // write NaN metrics.
    if (!s.primary.q_true.allFinite() || !s.replica.q_true.allFinite()) {
      std::ostringstream what;
      what << "the simulation diverged at t = " << s.t_s
           << " s (non-finite joint angles); lower the hand's stiffness or damping";
      throw RuntimeFault(what.str());
    }
    if (samples) samples->push_back(s);
    m.saturated_ticks += (s.primary.saturated_joints + s.replica.saturated_joints) > 0;
    const Vec3 e = s.primary.q_true - s.replica.q_true;
    const Vec3 f = s.primary.response.tau + s.replica.response.tau;
    if (s.t_s > kFreeStart && s.t_s <= kFreeEnd + 0.1) {
      sum_e_free += e.squaredNorm();
      sum_f_free += f.squaredNorm();
      ++m.free_samples;
    }
    if (s.t_s > kPressStart && s.t_s <= kPressEnd) {
      ++pressed;
      if (!s.replica.in_contact) continue;
      ++pressed_in_contact;
      sum_e_contact += e.squaredNorm();
      sum_f_contact += f.squaredNorm();
      sum_r_contact += s.replica.response.tau.squaredNorm();
      sum_fn += s.replica.contact_force_N.z();
      for (int j = 0; j < robot::kDof; ++j) {
        const double x = s.primary.response.tau[j], y = -s.replica.response.tau[j];
        sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
        ++n_mirror;
      }
    }
  }
  const auto rms = [](double sum, int n, int dims) { return n > 0 ? std::sqrt(sum / (n * dims)) : 0.0; };
  m.contact_samples = pressed_in_contact;
  m.tracking_rms_free_rad = rms(sum_e_free, m.free_samples, robot::kDof);
  m.force_sum_rms_free_Nm = rms(sum_f_free, m.free_samples, robot::kDof);
  m.tracking_rms_contact_rad = rms(sum_e_contact, pressed_in_contact, robot::kDof);
  m.force_sum_rms_contact_Nm = rms(sum_f_contact, pressed_in_contact, robot::kDof);
  m.replica_torque_rms_contact_Nm = rms(sum_r_contact, pressed_in_contact, robot::kDof);
  m.contact_fraction = pressed > 0 ? static_cast<double>(pressed_in_contact) / pressed : 0.0;
  m.contact_force_mean_N = pressed_in_contact > 0 ? sum_fn / pressed_in_contact : 0.0;
  if (n_mirror > 1) {
    const double cov = sxy / n_mirror - (sx / n_mirror) * (sy / n_mirror);
    const double vx = sxx / n_mirror - (sx / n_mirror) * (sx / n_mirror);
    const double vy = syy / n_mirror - (sy / n_mirror) * (sy / n_mirror);
    m.mirror_correlation = (vx > 0 && vy > 0) ? cov / std::sqrt(vx * vy) : 0.0;
  }
  return m;
}

}  // namespace tempo::sim
