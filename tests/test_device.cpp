// The device boundary (control/device.h): tempo's control stack reads a device's angles and writes its motor
// torques, and nothing else of it; the simulated Touch is one such device, and the simulated arm is that
// stack over it.
#include <gtest/gtest.h>

#include <vector>

#include "control/device.h"
#include "sim/arm.h"
#include "sim/sim_config.h"

namespace tempo::sim {
namespace {

// A device that reads back scripted angles and keeps every torque written.
class ScriptedDevice : public control::Device {
 public:
  explicit ScriptedDevice(std::vector<Vec3> angles) : angles_(std::move(angles)) {}
  Vec3 ReadAngles() override { return angles_.at(reads_++); }
  void WriteTorques(const Vec3& tau) override { written.push_back(tau); }
  std::vector<Vec3> written;
  size_t reads_ = 0;

 private:
  std::vector<Vec3> angles_;
};

TEST(ControlledArm, ReadsTheDevicesAnglesAndWritesItTheSaturatedMotorTorque) {
  const SimConfig config;
  const robot::RobotModel truth(LoadRobotOf(config));
  const Vec3 q0 = config.arm.nominal_pose_rad;
  ScriptedDevice device({q0, q0 + Vec3(1e-3, 0, 0)});
  control::ControlledArm arm(device, ArmController(truth, truth, config.arm, config.rates));
  arm.Reset(q0);
  EXPECT_EQ(arm.Sense().q, q0);
  EXPECT_EQ(device.reads_, 1u);
  int saturated = -1;
  const Vec3 small = arm.Actuate(Vec3(0.01, -0.02, 0.0), &saturated);
  EXPECT_EQ(saturated, 0);
  ASSERT_EQ(device.written.size(), 1u);
  EXPECT_EQ(device.written[0], small);  // what the stack computed is what the device got
  const control::JointResponse moved = arm.Sense();
  EXPECT_EQ(moved.q, q0 + Vec3(1e-3, 0, 0));
  EXPECT_GT(moved.dq[0], 0.0);  // the observers see the device move
  const double limit = truth.params().torque_limit_Nm;
  const Vec3 big = arm.Actuate(Vec3(10 * limit, 0.0, -10 * limit), &saturated);
  EXPECT_EQ(saturated, 2);
  EXPECT_DOUBLE_EQ(big[0], limit);
  EXPECT_DOUBLE_EQ(big[2], -limit);
  EXPECT_EQ(device.written.back(), big);
}

// The simulated arm is the stack over the simulated device: driving the two by hand gives its samples.
TEST(SimulatedDevice, UnderTheStackIsTheSimulatedArm) {
  SimConfig config;
  config.arm.encoder_noise_rad = 2e-4;
  const robot::RobotModel truth(LoadRobotOf(config));
  SimulatedArm arm(truth, config.arm, config.rates, config.paper, 7);
  SimulatedDevice device(truth, config.arm, config.rates, config.paper, 7);
  control::ControlledArm stack(device, ArmController(truth, truth, config.arm, config.rates));
  const Vec3 q0(0.0, 0.3, 0.7);
  arm.Reset(q0);
  device.Reset(q0);
  stack.Reset(Quantise(q0, truth.params().encoder_resolution_rad));
  for (int k = 0; k < 300; ++k) {
    const Vec3 tau_ref(0.02 * std::sin(0.01 * k), -0.05, 0.03);
    const control::JointResponse a = arm.Sense(), b = stack.Sense();
    ASSERT_EQ(a.q, b.q) << k;
    ASSERT_EQ(a.dq, b.dq) << k;
    ASSERT_EQ(a.tau, b.tau) << k;
    int saturated = 0;
    arm.Actuate(tau_ref);
    ASSERT_EQ(arm.sample().tau_motor, stack.Actuate(tau_ref, &saturated)) << k;
    arm.Advance(k * 1e-3, nullptr);
    device.Advance(k * 1e-3, nullptr);
    ASSERT_EQ(arm.plant().q, device.plant().q) << k;
    ASSERT_EQ(arm.sample().contact_force_N, device.contact_force_N()) << k;
  }
}

}  // namespace
}  // namespace tempo::sim
