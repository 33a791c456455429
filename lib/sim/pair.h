// The primary/replica pair under four-channel bilateral control, in one 1 kHz tick loop. The primary is
// driven by a force at its stylus (the operator's hand); the replica holds a pen on the paper.
#pragma once

#include <cstdint>

#include "sim/arm.h"
#include "sim/sim_config.h"

namespace tempo::sim {

struct PairSample {
  int64_t tick = 0;
  double t_s = 0.0;  // time at the end of the tick
  ArmSample primary;
  ArmSample replica;
};

class BilateralPair {
 public:
  // Both arms share the plant truth `truth` (two units of one product); each has its own controller.
  BilateralPair(const robot::RobotModel& truth, const SimConfig& config, uint64_t noise_seed = 0);

  // Both arms at rest, the replica at q_replica, the primary at q_primary.
  void Reset(const Vec3& q_primary, const Vec3& q_replica);
  // One control period: sense both, bilateral law, actuate, integrate under the hand force (on the
  // primary) and `replica_push` (on the replica's stylus, if any).
  const PairSample& Tick(StylusForce* hand, StylusForce* replica_push = nullptr);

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

// A hand as an impedance pulling the stylus towards a moving target: F = K (x_target(t) - x) - B v.
template <class Target>
class ImpedanceHand : public StylusForce {
 public:
  ImpedanceHand(Target target, double stiffness_Npm, double damping_Nspm)
      : target_(std::move(target)), k_(stiffness_Npm), b_(damping_Nspm) {}
  Vec3 Force(double t_s, const Vec3& tip, const Vec3& v) override {
    return k_ * (target_(t_s) - tip) - b_ * v;
  }

 private:
  Target target_;
  double k_, b_;
};

}  // namespace tempo::sim
