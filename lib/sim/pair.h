// The primary/replica pair under four-channel bilateral control, in one 1 kHz tick loop. The primary is
// driven by a force at its stylus (the operator's hand); the replica holds a pen on the paper.
#pragma once

#include <cstdint>
#include <optional>

#include "sim/arm.h"
#include "sim/sim_config.h"

namespace tempo::sim {

struct PairSample {
  int64_t tick = 0;
  double t_s = 0.0;  // time at the end of the tick
  ArmSample primary;
  ArmSample replica;
};

// What the replica's controller tracks in place of the primary's response, for a model in the loop while the
// operator holds the primary (run/corrected.h): a function of the two responses sensed this tick.
class ReplicaCommand {
 public:
  virtual ~ReplicaCommand() = default;
  virtual control::JointResponse Command(int64_t tick, const control::JointResponse& primary,
                                         const control::JointResponse& replica) = 0;
};

class BilateralPair {
 public:
  // Both arms share the plant truth `truth` (two units of one product); each has its own controller.
  BilateralPair(const robot::RobotModel& truth, const SimConfig& config, uint64_t noise_seed = 0);

  // Both arms at rest, the replica at q_replica, the primary at q_primary.
  void Reset(const Vec3& q_primary, const Vec3& q_replica);
  // One control period: sense both, bilateral law, actuate, integrate under the hand force (on the
  // primary) and `replica_push` (on the replica's stylus, if any). With `replica_command` the replica's
  // law tracks its command instead of the primary's response (the primary's law is unchanged).
  const PairSample& Tick(StylusForce* hand, StylusForce* replica_push = nullptr,
                         ReplicaCommand* replica_command = nullptr);

  const PairSample& sample() const { return sample_; }
  const SimulatedArm& primary() const { return primary_; }
  const SimulatedArm& replica() const { return replica_; }
  const SimConfig& config() const { return config_; }

 private:
  SimConfig config_;
  SimulatedArm primary_;
  SimulatedArm replica_;
  int64_t tick_ = 0;
  PairSample sample_;
};

// A hand as an impedance pulling the stylus towards a moving target: F = K (x_target(t) - x) - B v, plus,
// where lag_correction_s > 0, a push in the plane z = const (the paper's) that grows while the stylus lags
// the target: dF_lag/dt = (K / lag_correction_s) (x_target - x)_xy, |F_lag| <= lag_push_max_N (a person's
// correction of a lasting error; see writing::OperatorConfig). The push is the hand's memory, integrated
// over the time between calls.
template <class Target>
class ImpedanceHand : public StylusForce {
 public:
  ImpedanceHand(Target target, double stiffness_Npm, double damping_Nspm, double lag_correction_s = 0.0,
                double lag_push_max_N = 0.0)
      : target_(std::move(target)),
        k_(stiffness_Npm),
        b_(damping_Nspm),
        lag_s_(lag_correction_s),
        lag_max_N_(lag_push_max_N) {}
  Vec3 Force(double t_s, const Vec3& tip, const Vec3& v) override {
    const Vec3 error = target_(t_s) - tip;
    if (lag_s_ > 0.0) {
      const double dt = last_t_s_ ? t_s - *last_t_s_ : 0.0;
      last_t_s_ = t_s;
      lag_push_.template head<2>() += (k_ / lag_s_ * dt) * error.template head<2>();
      const double norm = lag_push_.norm();
      if (norm > lag_max_N_) lag_push_ *= lag_max_N_ / norm;
    }
    return k_ * error - b_ * v + lag_push_;
  }
  const Vec3& lag_push() const { return lag_push_; }

 private:
  Target target_;
  double k_, b_;
  double lag_s_, lag_max_N_;
  std::optional<double> last_t_s_;
  Vec3 lag_push_ = Vec3::Zero();
};

}  // namespace tempo::sim
