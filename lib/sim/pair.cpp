#include "sim/pair.h"

namespace tempo::sim {

BilateralPair::BilateralPair(const robot::RobotModel& truth, const SimConfig& config, uint64_t noise_seed)
    : config_(config),
      primary_(truth, config.arm, config.rates, std::nullopt, noise_seed),
      replica_(truth, config.arm, config.rates, config.paper, noise_seed + 1) {}

void BilateralPair::Reset(const Vec3& q_primary, const Vec3& q_replica) {
  primary_.Reset(q_primary);
  replica_.Reset(q_replica);
  tick_ = 0;
  sample_ = PairSample{};
}

const PairSample& BilateralPair::Tick(StylusForce* hand, StylusForce* replica_push,
                                      ReplicaCommand* replica_command) {
  const double t0 = config_.rates.TickToSeconds(tick_);
  const control::JointResponse& p = primary_.Sense();
  const control::JointResponse& r = replica_.Sense();
  const Vec3& Jp = primary_.controller().nominal().inertia_kgm2;
  const Vec3& Jr = replica_.controller().nominal().inertia_kgm2;
  primary_.Actuate(control::PrimaryTorqueReference(Jp, config_.gains, p, r));
  if (replica_command) {
    replica_.Actuate(
        control::ReplicaTorqueReference(Jr, config_.gains, replica_command->Command(tick_, p, r), r));
  } else {
    replica_.Actuate(control::ReplicaTorqueReference(Jr, config_.gains, p, r));
  }
  primary_.Advance(t0, hand);
  replica_.Advance(t0, replica_push);
  ++tick_;
  sample_.tick = tick_;
  sample_.t_s = config_.rates.TickToSeconds(tick_);
  sample_.primary = primary_.sample();
  sample_.replica = replica_.sample();
  return sample_;
}

}  // namespace tempo::sim
