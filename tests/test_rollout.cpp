// The autonomous loop owns safety: a model that outputs NaN, values far outside the training range, a command
// outside the workspace, a torque held at its limit or a missed deadline each end in a safe hold with the
// reason logged, and the rollout is still complete. The models here have zero LSTM weights, so their output
// is the fully connected layer's bias: a constant command chosen by the test (constant_model.h).
#include <gtest/gtest.h>

#include <cmath>

#include "constant_model.h"
#include "core/version.h"
#include "run/corrected.h"
#include "run/ensemble.h"
#include "run/rollout.h"
#include "run/sources.h"

namespace tempo {
namespace {

run::RunConfig Config() { return run::LoadRunConfig(DataDir() + "/configs/run.json"); }

TEST(Rollout, AModelCommandingTheStartPoseHoldsStillWithoutSafetyHold) {
  const run::RunConfig c = Config();
  const Eigen::Vector3d q0 = StartOf(c, "A");
  const run::RolloutResult r = run::Rollout(ConstantModel(Hold(q0)), "constant.h5", c, "A", 1.0, {});
  EXPECT_FALSE(r.held) << r.hold_reason;
  EXPECT_EQ(r.log.size(), 4500);  // 2 x 1 s + 2 s + 0.5 s at 1 kHz
  EXPECT_EQ(r.model_steps, 225);  // every 20 ticks
  EXPECT_LT((r.log.replica.q_rad.bottomRows(1).transpose() - q0).norm(), 2e-3);
  EXPECT_FALSE(r.verdict.success);
  EXPECT_EQ(r.verdict.reason, judge::Reason::kUnfinished);  // it never writes
}

// A model trained at a rate scaled with the command is stepped at that rate: every 20 T / rate_reference_s
// ticks, at the nearest tick; a command so short that the model would step faster than the loop is refused.
TEST(Rollout, AModelAtAScaledRateIsSteppedInProportionToTheCommand) {
  const run::RunConfig c = Config();
  model::ModelArtifact m = ConstantModel(Hold(StartOf(c, "A")));
  m.rates.rate_reference_s = 2.0;
  EXPECT_EQ(run::Rollout(m, "scaled.h5", c, "A", 1.0, {}).model_steps, 450);  // 4500 ticks, 10 a step
  const run::RolloutResult slow = run::Rollout(m, "scaled.h5", c, "A", 3.0, {});
  EXPECT_EQ(slow.log.size(), 8500);  // 2 x 3 s + 2 s + 0.5 s
  EXPECT_EQ(slow.model_steps, 284);  // steps at the ticks nearest 30 n below 8500
  const run::RolloutResult odd = run::Rollout(m, "scaled.h5", c, "A", 0.7, {});
  EXPECT_EQ(odd.model_steps, (odd.log.size() + 6) / 7);  // 7 ticks a step
  EXPECT_THROW(run::Rollout(m, "scaled.h5", c, "A", 0.05, {}), DataError);
}

// A time map changes the command the model is told, and with it the model's rate, never the trial: the
// rollout lasts and is judged by the completion time asked for.
TEST(Rollout, ATimeMapTellsTheModelAnotherCommandAndJudgesTheOneAskedFor) {
  const run::RunConfig c = Config();
  model::ModelArtifact m = ConstantModel(Hold(StartOf(c, "A")));
  m.rates.rate_reference_s = 2.0;  // a step every 10 T ticks
  m.time_maps["A"] = {{2.0, 4.0}, {3.0, 6.0}};
  const run::RolloutResult r = run::Rollout(m, "timed.json", c, "A", 2.0, {});
  EXPECT_EQ(r.model_command_s, 3.0);
  EXPECT_EQ(r.log.size(), 6500);  // 2 x 2 s + 2 s + 0.5 s: the trial's command
  EXPECT_EQ(r.log.commanded_time_s, 2.0);
  EXPECT_EQ(r.model_steps, (6500 + 29) / 30);  // every 10 x 3 ticks: the model's
  EXPECT_EQ(run::RolloutSummary(r)["model_command_s"], 3.0);
  const run::RolloutResult b = run::Rollout(m, "timed.json", c, "B", 2.0, {});  // no map for B
  EXPECT_EQ(b.model_command_s, 2.0);
  EXPECT_EQ(b.model_steps, (6500 + 19) / 20);
}

// The replica behind the device boundary: through the simulated Touch's device library
// (control/tempo_device.h) a rollout is the in-process one bit for bit; a library that is missing, none, of
// another ABI, or that fails to open is refused naming the file.
TEST(Rollout, ThroughTheSimulatedDeviceLibraryIsTheInProcessRolloutBitForBit) {
  const run::RunConfig in_process = Config();
  nlohmann::json j = run::RunConfigToJson(in_process);
  j["device"] = {{"plugin", TEMPO_SIM_DEVICE}};
  const run::RunConfig plugin = run::ReadRunConfig(JsonReader(j, "plugin.json"));
  ASSERT_TRUE(plugin.device.has_value());
  EXPECT_EQ(run::RunConfigToJson(plugin)["device"]["plugin"], TEMPO_SIM_DEVICE);
  const model::ModelArtifact m = model::ReadModel(DataDir() + "/../models/sl-ti.json");
  run::RolloutOptions o;
  o.perturbation = run::DrawPerturbation({}, 17);
  const run::RolloutResult a = run::Rollout(m, "sl-ti.json", in_process, "A", 3.0, o);
  const run::RolloutResult b = run::Rollout(m, "sl-ti.json", plugin, "A", 3.0, o);
  EXPECT_TRUE(a.verdict.success) << judge::ReasonName(
      a.verdict.reason);  // it writes: the pen is on the paper
  EXPECT_GT(a.log.contact_force_N.cwiseAbs().maxCoeff(), 0.1);
  EXPECT_EQ(a.log.replica.q_rad, b.log.replica.q_rad);
  EXPECT_EQ(a.log.replica.tau_res_Nm, b.log.replica.tau_res_Nm);
  EXPECT_EQ(a.log.pen_tip_m, b.log.pen_tip_m);
  EXPECT_EQ(a.log.contact_force_N, b.log.contact_force_N);
  EXPECT_EQ(a.verdict.completion_time_s, b.verdict.completion_time_s);

  auto refused = [&](const nlohmann::json& device, const std::string& expected, ExitCode code) {
    nlohmann::json bad = run::RunConfigToJson(in_process);
    bad["device"] = device;
    try {
      const run::RunConfig c = run::ReadRunConfig(JsonReader(bad, "bad.json"));
      run::Rollout(m, "sl-ti.json", c, "A", 3.0, o);
      ADD_FAILURE() << "accepted " << device.dump();
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_EQ(e.code(), code) << e.what();
    }
  };
  refused({{"plugin", "/nonexistent/device.so"}}, "/nonexistent/device.so: /: cannot load the device library",
          ExitCode::kBadConfig);
  refused({{"plugin", TEMPO_NOT_A_DEVICE}}, "not a tempo device library (no tempo_device_entry)",
          ExitCode::kBadConfig);
  refused({{"plugin", TEMPO_WRONG_ABI_DEVICE}}, "a device of ABI 2; this tempo speaks 1",
          ExitCode::kBadConfig);
  refused({{"plugin", TEMPO_SIM_DEVICE}, {"config", {{"port", 3}}}},
          "the device did not open:", ExitCode::kBadData);
  refused({{"plugin", TEMPO_SIM_DEVICE}, {"config", 3}}, "bad.json: /device/config: expected an object",
          ExitCode::kBadConfig);
  refused({{"plug", TEMPO_SIM_DEVICE}}, "bad.json: /device", ExitCode::kBadConfig);
  refused("usb", "bad.json: /device: expected \"sim\"", ExitCode::kBadConfig);
}

// An ensemble's command is the mean of its members' predictions (here two constant models 0.5 apart on
// every feature), and an ensemble of one model twice runs exactly as the model alone.
TEST(Rollout, AnEnsembleCommandsTheMeanOfItsMembers) {
  const run::RunConfig c = Config();
  const Eigen::Vector3d q0 = StartOf(c, "A");
  const model::ModelArtifact alone = ConstantModel(Hold(q0));
  model::ModelArtifact ahead = alone;
  ahead.weights["fc.bias"].data.assign(9, 0.75f);  // 0.25 of the range (2) further: 0.5 in units
  model::ModelArtifact pair = alone;
  pair.members = {alone, ahead};
  run::ModelSource source(pair, 1.0, 0, 0.1, 0.0);
  const std::array<double, 9> response{};
  std::array<double, 9> out{};
  source.Step(response.data(), 0.0, out.data());
  const std::array<double, 9> hold = Hold(q0);
  for (int f = 0; f < 9; ++f) EXPECT_NEAR(out[f], hold[f] + 0.25, 1e-6) << f;
  model::ModelArtifact twice = alone;
  twice.members = {alone, alone};
  const run::RolloutResult a = run::Rollout(alone, "alone.h5", c, "A", 1.0, {});
  const run::RolloutResult b = run::Rollout(twice, "twice.json", c, "A", 1.0, {});
  EXPECT_EQ(a.log.replica.q_rad, b.log.replica.q_rad);
  EXPECT_EQ(a.log.primary.q_rad, b.log.primary.q_rad);
}

// The replica's gains when it runs alone (run config replica_gains; run.json stiffens the replica,
// run-paper.json sets none): the simulator's unless set, a key left out keeps the simulator's, written back
// only when set. Set to the simulator's the rollout is the same bit for bit; with the position gains doubled
// the replica ends nearer a command it has to be pulled to against its static friction.
TEST(Rollout, ReplicaGainsReplaceTheSimulatorsForTheReplicaAlone) {
  const run::RunConfig plain = run::LoadRunConfig(DataDir() + "/configs/run-paper.json");
  EXPECT_FALSE(plain.replica_gains.has_value());
  EXPECT_EQ(run::ReplicaGains(plain).kp, plain.record.sim.gains.kp);
  EXPECT_FALSE(run::RunConfigToJson(plain).contains("replica_gains"));
  const nlohmann::json same{{"record", "configs/record.json"}, {"replica_gains", {{"kp", 121.0}}}};
  const run::RunConfig as_sim = run::ReadRunConfig(JsonReader(same, "same.json"));
  EXPECT_TRUE(as_sim.replica_gains.has_value());
  EXPECT_EQ(run::ReplicaGains(as_sim).kd, plain.record.sim.gains.kd);  // kept
  EXPECT_EQ(run::RunConfigToJson(as_sim)["replica_gains"]["kf"], plain.record.sim.gains.kf);
  const nlohmann::json twice{{"record", "configs/record.json"},
                             {"replica_gains", {{"kp", 242.0}, {"kd", 44.0}}}};
  const run::RunConfig stiff = run::ReadRunConfig(JsonReader(twice, "twice.json"));
  EXPECT_EQ(run::ReplicaGains(stiff).kp, 242.0);
  EXPECT_EQ(stiff.record.sim.gains.kp, plain.record.sim.gains.kp);  // the simulator's stay the pair's
  const nlohmann::json bad{{"replica_gains", {{"kq", 1.0}}}};
  EXPECT_THROW(run::ReadRunConfig(JsonReader(bad, "bad.json")), ConfigError);

  Eigen::Vector3d q = StartOf(plain, "A");
  q[0] += 0.15;  // 150 mrad from the start on the base joint, pen in the air
  const model::ModelArtifact m = ConstantModel(Hold(q));
  const run::RolloutResult a = run::Rollout(m, "m.h5", plain, "A", 1.0, {});
  const run::RolloutResult b = run::Rollout(m, "m.h5", as_sim, "A", 1.0, {});
  EXPECT_EQ(a.log.replica.q_rad, b.log.replica.q_rad);
  const run::RolloutResult c = run::Rollout(m, "m.h5", stiff, "A", 1.0, {});
  const double error_plain = std::abs(a.log.replica.q_rad.bottomRows(1)(0, 0) - q[0]);
  const double error_stiff = std::abs(c.log.replica.q_rad.bottomRows(1)(0, 0) - q[0]);
  EXPECT_LT(error_stiff, 0.75 * error_plain) << error_plain << " " << error_stiff;
}

TEST(Rollout, ANonFinitePredictionEndsInASafeHold) {
  const run::RunConfig c = Config();
  run::RolloutOptions o;
  o.inject_at_s = 0.5;
  o.inject_value = std::nan("");
  const run::RolloutResult r = run::Rollout(ConstantModel(Hold(StartOf(c, "B"))), "nan.h5", c, "B", 1.0, o);
  EXPECT_TRUE(r.held);
  EXPECT_EQ(r.hold_reason, "non-finite prediction");
  EXPECT_NEAR(r.hold_at_s, 0.5, 0.021);
  EXPECT_EQ(r.log.size(), 4500);  // the rollout runs to its end, holding
  EXPECT_TRUE(r.log.primary.q_rad.allFinite());
  EXPECT_TRUE(r.log.replica.q_rad.allFinite());
}

TEST(Rollout, APredictionFarOutsideTheTrainingRangeEndsInASafeHold) {
  const run::RunConfig c = Config();
  run::RolloutOptions o;
  o.inject_at_s = 0.2;
  o.inject_value = 50.0;  // units; the range is 2 wide, the margin 0.5 of it
  const run::RolloutResult r = run::Rollout(ConstantModel(Hold(StartOf(c, "C"))), "far.h5", c, "C", 1.0, o);
  EXPECT_EQ(r.hold_reason, "prediction out of range");
  // Held where it was: the replica does not follow the wild command.
  EXPECT_LT((r.log.replica.q_rad.row(r.log.size() - 1) - r.log.replica.q_rad.row(150)).norm(), 5e-3);
}

TEST(Rollout, ACommandOutsideTheJointLimitsEndsInASafeHold) {
  const run::RunConfig c = Config();
  Eigen::Vector3d q = StartOf(c, "A");
  q[0] = 1.5;  // q1 limit is 0.98 rad
  const run::RolloutResult r = run::Rollout(ConstantModel(Hold(q)), "limits.h5", c, "A", 1.0, {});
  EXPECT_EQ(r.hold_reason, "command outside the workspace");
  EXPECT_NEAR(r.hold_at_s, 0.0, 1e-9);
  EXPECT_LT(std::abs(r.log.replica.q_rad(r.log.size() - 1, 0) - StartOf(c, "A")[0]), 5e-3);
}

// Under the demonstrations' gains (run-paper.json) the force command saturates the motor from the first
// tick, so the hold comes exactly saturation_hold_s in (with run.json's stiffer gains the position term
// holds against it for a while first), when the velocity limit does not come first: the joint, driven at its
// torque limit, passes the default 10 rad/s within 0.1 s, and that is held for as it happens.
TEST(Rollout, ATorqueHeldAtItsLimitEndsInASafeHold) {
  run::RunConfig c = run::LoadRunConfig(DataDir() + "/configs/run-paper.json");
  std::array<double, 9> command = Hold(StartOf(c, "A"));
  command[6] =
      2.0;  // the primary "feels" 2 N m on joint 1: the force channel drives the replica to its limit
  const run::RolloutResult fast = run::Rollout(ConstantModel(command), "torque.h5", c, "A", 1.0, {});
  EXPECT_EQ(fast.hold_reason, "velocity limit");
  EXPECT_LT(fast.hold_at_s, c.safety.saturation_hold_s);
  const int64_t k = std::llround(fast.hold_at_s * 1000.0);  // the tick the velocity passed the limit at
  EXPECT_GT(fast.log.replica.dq_radps.row(k).cwiseAbs().maxCoeff(), 10.0);
  EXPECT_LE(fast.log.replica.dq_radps.topRows(k).cwiseAbs().maxCoeff(), 10.0);
  c.safety.velocity_limit_radps = 1000.0;
  const run::RolloutResult r = run::Rollout(ConstantModel(command), "torque.h5", c, "A", 1.0, {});
  EXPECT_EQ(r.hold_reason, "torque limit");
  EXPECT_NEAR(r.hold_at_s, c.safety.saturation_hold_s, 0.01);
  EXPECT_GT(r.log.saturation_ticks, 150);
}

TEST(Rollout, AMissedDeadlineInRealTimeModeEndsInASafeHold) {
  run::RunConfig c = Config();
  c.safety.deadline_overrun_periods = 1e-6;  // any lateness at all counts as an overrun
  run::RolloutOptions o;
  o.realtime = true;
  const run::RolloutResult r = run::Rollout(ConstantModel(Hold(StartOf(c, "A"))), "rt.h5", c, "A", 0.1, o);
  EXPECT_EQ(r.hold_reason, "deadline overrun");
  EXPECT_TRUE(r.realtime.enabled);
  EXPECT_GT(r.realtime.max_latency_us, 0.0);
}

TEST(Rollout, RefusesATaskTheModelWasNotTrainedFor) {
  const run::RunConfig c = Config();
  model::ModelArtifact m = ConstantModel(Hold(StartOf(c, "A")));
  m.tasks = {"A", "B", "D"};
  EXPECT_THROW(run::Rollout(m, "abd.h5", c, "C", 3.0, {}), DataError);
  m.tasks = {"A", "B", "C"};
  m.trained_times = {{"A", {3.0}}, {"C", {2.0}}};  // one-hot of three tasks, data for two
  EXPECT_THROW(run::Rollout(m, "ac.h5", c, "B", 3.0, {}), DataError);
  EXPECT_NO_THROW(run::Rollout(m, "ac.h5", c, "C", 0.5, {}));
}

// The temporal ensemble: one step's chunk passes through; longer chunks average every chunk's prediction of
// the step (the chunk made a steps ago, its element a), fewer at the start, weighted from the oldest.
// The operator corrects the model (run/corrected.h): the record grid with the model's share of the replica's
// command. A small grid: A at 2 s, twice.
run::RunConfig SmallGrid() {
  run::RunConfig c = Config();
  c.record.grid = {{"A", {2.0}}};
  c.record.repetitions = 2;
  return c;
}

void ExpectSameData(const data::Demonstration& a, const data::Demonstration& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.replica.q_rad, b.replica.q_rad);
  EXPECT_EQ(a.replica.tau_res_Nm, b.replica.tau_res_Nm);
  EXPECT_EQ(a.primary.q_rad, b.primary.q_rad);
  EXPECT_EQ(a.primary.tau_res_Nm, b.primary.tau_res_Nm);
  EXPECT_EQ(a.pen_tip_m, b.pen_tip_m);
}

TEST(Corrected, AtShareZeroTheRecordingIsTheDemonstrations) {
  const run::RunConfig c = SmallGrid();
  run::CorrectionOptions o;
  o.model_share = 0.0;
  const run::CorrectionResult r =
      run::RecordCorrected(ConstantModel(Hold(StartOf(c, "A"))), "constant.h5", c, o);
  const data::Recording plain = record::RecordGrid(c.record, nullptr);
  ASSERT_EQ(r.recorded, 2);
  ASSERT_EQ(r.recording.demos.size(), 2u);
  EXPECT_EQ(r.recording.source, "corrected");
  for (size_t i = 0; i < 2; ++i) ExpectSameData(r.recording.demos[i], plain.demos[i]);
  EXPECT_TRUE(r.holds.empty());
}

// A model that holds the start pose keeps the replica there while the operator writes on the primary: the
// label (the primary's response) is the operator's letter, the replica's pen never reaches the paper.
TEST(Corrected, AtShareOneTheModelAloneMovesTheReplicaAndTheOperatorMovesThePrimary) {
  const run::RunConfig c = SmallGrid();
  const run::CorrectionResult r =
      run::RecordCorrected(ConstantModel(Hold(StartOf(c, "A"))), "constant.h5", c, {});
  ASSERT_EQ(r.recording.demos.size(), 2u);
  EXPECT_EQ(r.passed, 0);
  for (const data::Demonstration& d : r.recording.demos) {
    const auto travel = [](const data::Trace& q) {
      return (q.rowwise() - q.row(0)).rowwise().norm().maxCoeff();
    };
    EXPECT_LT(travel(d.replica.q_rad), 0.03);  // the start pose's variability, then held
    EXPECT_GT(travel(d.primary.q_rad), 0.1);   // the operator's letter
    EXPECT_EQ(d.contact_force_N.col(2).cwiseAbs().maxCoeff(), 0.0);
  }
}

// A prediction the loop would refuse hands the replica back to the operator from that step on: a model
// whose first prediction is outside the joint limits leaves plain demonstrations, the hand-back logged.
TEST(Corrected, APredictionOutsideTheWorkspaceHandsTheReplicaBackToTheOperator) {
  const run::RunConfig c = SmallGrid();
  Eigen::Vector3d q = StartOf(c, "A");
  q[0] = 1.5;  // q1 limit is 0.98 rad
  const run::CorrectionResult r = run::RecordCorrected(ConstantModel(Hold(q)), "limits.h5", c, {});
  const data::Recording plain = record::RecordGrid(c.record, nullptr);
  ASSERT_EQ(r.holds.size(), 2u);
  EXPECT_EQ(r.holds[0].at("reason"), "command outside the workspace");
  // The model starts lead_s (0.2 s) before the operator's onset (idle_before_s).
  EXPECT_NEAR(r.holds[0].at("at_s").get<double>(), c.record.op.idle_before_s - 0.2, 1e-9);
  for (size_t i = 0; i < 2; ++i) ExpectSameData(r.recording.demos[i], plain.demos[i]);
}

TEST(Corrected, RefusesATaskTheModelWasNotTrainedFor) {
  const run::RunConfig c = SmallGrid();
  model::ModelArtifact m = ConstantModel(Hold(StartOf(c, "A")));
  m.tasks = {"B", "C"};
  EXPECT_THROW(run::RecordCorrected(m, "bc.h5", c, {}), DataError);
}

TEST(TemporalEnsemble, OneStepChunksAreThePredictionItself) {
  run::TemporalEnsemble e(1, 2, 0.7);
  for (double v : {1.5, -2.0, 4.0}) {
    double* c = e.NextChunk();
    c[0] = v;
    c[1] = 10 * v;
    const double* out = e.Command();
    EXPECT_EQ(out[0], v);
    EXPECT_EQ(out[1], 10 * v);
  }
}

TEST(TemporalEnsemble, AveragesEveryChunksPredictionOfTheStepWeightedFromTheOldest) {
  // Chunk made at step s predicts step s + a as 100 s + a (feature 0) and its negative (feature 1).
  auto run = [](double m) {
    run::TemporalEnsemble e(3, 2, m);
    std::vector<double> commands;
    for (int s = 0; s < 5; ++s) {
      double* c = e.NextChunk();
      for (int a = 0; a < 3; ++a) {
        c[2 * a] = 100.0 * s + a;
        c[2 * a + 1] = -(100.0 * s + a);
      }
      const double* out = e.Command();
      EXPECT_EQ(out[1], -out[0]);
      commands.push_back(out[0]);
    }
    return commands;
  };
  const std::vector<double> equal = run(0.0);
  // Step 0: chunk 0's element 0. Step 1: chunk 0's element 1 (1) and chunk 1's element 0 (100). Step 4:
  // chunks 2, 3, 4: 202, 301, 400.
  EXPECT_DOUBLE_EQ(equal[0], 0.0);
  EXPECT_DOUBLE_EQ(equal[1], (1.0 + 100.0) / 2);
  EXPECT_DOUBLE_EQ(equal[2], (2.0 + 101.0 + 200.0) / 3);
  EXPECT_DOUBLE_EQ(equal[4], (202.0 + 301.0 + 400.0) / 3);
  const std::vector<double> old = run(1.0);  // weights 1, e^-1, e^-2 from the oldest
  const double w1 = std::exp(-1.0), w2 = std::exp(-2.0);
  EXPECT_DOUBLE_EQ(old[1], (1.0 + w1 * 100.0) / (1 + w1));
  EXPECT_DOUBLE_EQ(old[4], (202.0 + w1 * 301.0 + w2 * 400.0) / (1 + w1 + w2));
  EXPECT_LT(old[4], equal[4]);
  EXPECT_GT(run(-1.0)[4], equal[4]);  // the newest weighs most
}

}  // namespace
}  // namespace tempo
