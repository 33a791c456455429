// The simulated operator's forces on the styli of one demonstration: the hand on the primary's (an impedance
// pulling toward the writing plan's point, sim::ImpedanceHand, with the lag push) and, in a disturbed
// demonstration, the pushes on the replica's. What acts on a robot from outside it is the world's, not
// tempo's: a device that simulates the pair applies these (lib/device), in process or behind the device
// boundary, from the same description; as JSON it carries every double exactly.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/json_reader.h"
#include "sim/arm.h"
#include "writing/plan.h"

namespace tempo::writing {

struct OperatorForces {
  WritingPlan plan;
  double hand_stiffness_Npm = 200.0, hand_damping_Nspm = 4.0;
  double lag_correction_s = 0.0, lag_push_max_N = 1.0;
  Disturbance disturbance;  // force_N 0: no pushes
  uint64_t seed = 0;        // of the pushes' times and directions
};

// The operator's forces of a demonstration planned with `op` (its hand, its disturbance).
OperatorForces OperatorForcesOf(const WritingPlan& plan, const OperatorConfig& op, uint64_t seed);

// The hand on the primary's stylus; holds a reference to `f`, which must outlive it.
std::unique_ptr<sim::StylusForce> Hand(const OperatorForces& f);
// The pushes on the replica's stylus; null without a disturbance. Holds no reference to `f`.
std::unique_ptr<sim::StylusForce> Pushes(const OperatorForces& f);

nlohmann::json OperatorForcesToJson(const OperatorForces& f);
// Throws InputError at the reader's file and path.
OperatorForces OperatorForcesFromJson(JsonReader r);

}  // namespace tempo::writing
