// The four variants: the commands enter where docs/design.md's table ("Models") says, the real-time engine
// computes what libtorch computes, and the artifact keeps the weights exactly under PyTorch's names.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>

#include "artifact_of.h"
#include "core/error.h"
#include "model/artifact.h"
#include "model/engine.h"
#include "train/lstm_module.h"

namespace tempo {
namespace {

model::ModelSpec Spec(model::Variant v, int layers = 8, int hidden = 50) {
  model::ModelSpec s;
  s.variant = v;
  s.layers = layers;
  s.hidden = hidden;
  return s;
}

torch::Tensor Task(int k) {
  torch::Tensor t = torch::zeros({1, 3});
  t[0][k] = 1.0;
  return t;
}

class EveryVariant : public testing::TestWithParam<model::Variant> {};

TEST_P(EveryVariant, CommandsEnterWhereTheTableSays) {
  torch::manual_seed(3);
  const model::ModelSpec spec = Spec(GetParam(), 4, 16);
  train::VariantLstm m(spec);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::rand({1, 30, 9});
  const torch::Tensor slow = torch::full({1, 1}, 0.9), fast = torch::full({1, 1}, 0.1);
  const torch::Tensor base = m->Lower(x, slow, Task(0));
  const double lower_by_time = (m->Lower(x, fast, Task(0)) - base).abs().max().item<double>();
  const double lower_by_task = (m->Lower(x, slow, Task(1)) - base).abs().max().item<double>();
  const double out_by_time =
      (m->forward(x, fast, Task(0)) - m->forward(x, slow, Task(0))).abs().max().item<double>();
  const double out_by_task =
      (m->forward(x, slow, Task(1)) - m->forward(x, slow, Task(0))).abs().max().item<double>();
  // Before the last LSTM layer a command changes something exactly when it enters at the first layer.
  if (spec.time_first())
    EXPECT_GT(lower_by_time, 1e-4);
  else
    EXPECT_EQ(lower_by_time, 0.0);
  if (spec.task_first())
    EXPECT_GT(lower_by_task, 1e-4);
  else
    EXPECT_EQ(lower_by_task, 0.0);
  // Both commands change the output in every variant.
  EXPECT_GT(out_by_time, 1e-4);
  EXPECT_GT(out_by_task, 1e-4);
  EXPECT_EQ(spec.lower_layers(), spec.split() ? 3 : 4);
}

TEST_P(EveryVariant, TheEngineComputesWhatLibtorchComputesAtThePapersSize) {
  torch::manual_seed(11);
  train::VariantLstm m(Spec(GetParam()));
  const model::ModelArtifact a = ArtifactOf(m);
  std::vector<std::unique_ptr<model::LstmEngine>> engines;
  for (const model::Kernels* k : model::AvailableKernels())
    engines.push_back(std::make_unique<model::LstmEngine>(a, k));
  torch::NoGradGuard no_grad;
  const int steps = 120;
  const torch::Tensor x = torch::rand({1, steps, 9});
  const torch::Tensor time = torch::full({1, 1}, 0.37);
  const torch::Tensor expected = m->forward(x, time, Task(2)).contiguous();
  const float task[3] = {0.0f, 0.0f, 1.0f};
  for (const auto& engine : engines) {
    double worst = 0.0;
    for (int run = 0; run < 2; ++run) {  // Reset() restores the zero state
      engine->Reset();
      for (int k = 0; k < steps; ++k) {
        const float* y = engine->StepNormalised(x[0][k].contiguous().data_ptr<float>(), 0.37f, task);
        for (int f = 0; f < 9; ++f)
          worst = std::max(worst, std::abs(static_cast<double>(y[f]) - expected[0][k][f].item<double>()));
      }
    }
    EXPECT_LT(worst, 1e-5) << engine->kernels_name();
    EXPECT_GT(worst, 0.0) << "the engine and libtorch agree to the last bit: is the comparison running?";
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, EveryVariant,
                         testing::Values(model::Variant::kSITI, model::Variant::kSLTL, model::Variant::kSITL,
                                         model::Variant::kSLTI),
                         [](const testing::TestParamInfo<model::Variant>& p) {
                           std::string n = model::VariantName(p.param);
                           n.erase(std::remove(n.begin(), n.end(), '-'), n.end());
                           return n;
                         });

// A model with action chunks: the fully connected layer gives chunk_steps x 9 outputs, and the engine
// computes all of them as libtorch does; the artifact keeps chunk_steps.
TEST(ModelArtifact, ActionChunksRunInTheEngineAndRoundTrip) {
  torch::manual_seed(13);
  model::ModelSpec spec = Spec(model::Variant::kSITL, 3, 16);
  spec.chunk_steps = 4;
  train::VariantLstm m(spec);
  model::ModelArtifact a = ArtifactOf(m);
  EXPECT_EQ(a.weights.at("fc.weight").shape, (std::vector<int64_t>{36, 16}));
  model::LstmEngine engine(a);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::rand({1, 20, 9});
  const torch::Tensor expected = m->forward(x, torch::full({1, 1}, 0.6), Task(1)).contiguous();
  ASSERT_EQ(expected.size(2), 36);
  const float task[3] = {0.0f, 1.0f, 0.0f};
  double worst = 0.0;
  for (int k = 0; k < 20; ++k) {
    const float* y = engine.StepNormalised(x[0][k].contiguous().data_ptr<float>(), 0.6f, task);
    for (int o = 0; o < 36; ++o)
      worst = std::max(worst, std::abs(static_cast<double>(y[o]) - expected[0][k][o].item<double>()));
  }
  EXPECT_LT(worst, 1e-5);
  a.dataset = "d.h5";
  a.rates.model_hz = 50;
  const std::string path = testing::TempDir() + "/tempo_model_chunks.h5";
  model::WriteModel(path, a);
  EXPECT_EQ(model::ReadModel(path).spec.chunk_steps, 4);
  std::filesystem::remove(path);
}

// A model with the phase input: the first layer's input is the response, then the phase; the engine
// computes what libtorch computes given the phase, and in units it steps the letter's clock itself,
// min(k x step / T, kPhaseCap) from Reset(). The artifact keeps phase_input.
TEST(ModelArtifact, ThePhaseInputFollowsTheResponseAndTheEngineKeepsTheClock) {
  torch::manual_seed(17);
  model::ModelSpec spec = Spec(model::Variant::kSITI, 2, 8);
  spec.phase_input = true;
  EXPECT_EQ(spec.first_input_size(), 9 + 1 + 1 + 3);
  train::VariantLstm m(spec);
  model::ModelArtifact a = ArtifactOf(m);
  EXPECT_EQ(a.weights.at("lstm.weight_ih_l0").shape, (std::vector<int64_t>{32, 14}));
  torch::NoGradGuard no_grad;
  const int steps = 80;
  const double T = 1.2;  // 60 steps of 20 ms: the phase reaches the cap at step 66
  torch::Tensor x = torch::rand({1, steps, 10});
  for (int k = 0; k < steps; ++k) x[0][k][9] = model::PhaseAt(k, 0.02, T);
  EXPECT_FLOAT_EQ(x[0][79][9].item<float>(), static_cast<float>(model::kPhaseCap));
  const torch::Tensor expected = m->forward(x, torch::full({1, 1}, 0.5), Task(0)).contiguous();
  a.normalisation.time_min_s = 0.2;  // T = 1.2 s normalises to 0.5
  a.normalisation.time_max_s = 2.2;
  model::LstmEngine by_phase(a), by_clock(a);
  const float task[3] = {1.0f, 0.0f, 0.0f};
  double worst = 0.0, clock = 0.0;
  for (int k = 0; k < steps; ++k) {
    const torch::Tensor row = x[0][k].contiguous();
    const float* y = by_phase.StepNormalised(row.data_ptr<float>(), 0.5f, task, row[9].item<float>());
    std::vector<double> response(row.data_ptr<float>(), row.data_ptr<float>() + 9), out(9);
    by_clock.Step(response.data(), T, 0, out.data());
    for (int f = 0; f < 9; ++f) {
      worst = std::max(worst, std::abs(static_cast<double>(y[f]) - expected[0][k][f].item<double>()));
      clock = std::max(clock, std::abs(out[f] - static_cast<double>(y[f])));
    }
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_LT(clock, 1e-6);
  a.dataset = "d.h5";
  a.rates.model_hz = 50;
  const std::string path = testing::TempDir() + "/tempo_model_phase.h5";
  model::WriteModel(path, a);
  EXPECT_TRUE(model::ReadModel(path).spec.phase_input);
  std::filesystem::remove(path);
}

TEST(ModelArtifact, KeepsWeightsExactlyUnderPyTorchNames) {
  torch::manual_seed(5);
  train::VariantLstm m(Spec(model::Variant::kSLTI, 3, 8));
  model::ModelArtifact a = ArtifactOf(m);
  a.dataset = "d.h5";
  a.rates.model_hz = 50;
  const std::string path = testing::TempDir() + "/tempo_model_roundtrip.h5";
  model::WriteModel(path, a);
  const model::ModelArtifact r = model::ReadModel(path);
  EXPECT_EQ(r.spec.variant, model::Variant::kSLTI);
  EXPECT_EQ(r.spec.layers, 3);
  EXPECT_EQ(r.spec.chunk_steps, 1);
  EXPECT_FALSE(r.spec.phase_input);
  ASSERT_EQ(r.weights.size(), a.weights.size());
  for (const auto& [name, t] : a.weights) EXPECT_EQ(r.weights.at(name).data, t.data) << name;
  EXPECT_TRUE(r.weights.count("lstm.weight_ih_l1"));
  EXPECT_TRUE(r.weights.count("lstm_last.weight_ih_l0"));
  EXPECT_EQ(r.weights.at("lstm_last.weight_ih_l0").shape,
            (std::vector<int64_t>{32, 8 + 1}));  // + the time command
  EXPECT_EQ(r.weights.at("lstm.weight_ih_l0").shape,
            (std::vector<int64_t>{32, 9 + 3}));  // + the task one-hot
  // Loaded back into a module, it computes the same.
  train::VariantLstm back(r.spec);
  train::ImportWeights(back, r.weights, path);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::rand({2, 10, 9});
  const torch::Tensor t = torch::rand({2, 1}), k = torch::ones({2, 3});
  EXPECT_TRUE(torch::equal(m->forward(x, t, k), back->forward(x, t, k)));
  std::filesystem::remove(path);
}

// An ensemble manifest (schemas/model.md, "Ensembles"): its members are read from paths relative to the
// manifest's folder and must be models of one variant, dataset and rate; anything else is refused with the
// manifest and the member named.
TEST(ModelArtifact, AnEnsembleManifestReadsItsMembersAndRefusesMembersThatDiffer) {
  const std::string dir = testing::TempDir() + "/tempo_ensemble";
  std::filesystem::create_directories(dir + "/s2");
  torch::manual_seed(3);
  auto write = [&](const std::string& file, model::Variant v, int hidden) {
    train::VariantLstm m(Spec(v, 2, hidden));
    model::ModelArtifact a = ArtifactOf(m);
    a.dataset = "d.h5";
    a.rates.model_hz = 50;
    model::WriteModel(dir + "/" + file, a);
    return a;
  };
  const model::ModelArtifact one = write("one.h5", model::Variant::kSITI, 4);
  write("s2/two.h5", model::Variant::kSITI, 6);  // another size is fine: the same inputs and outputs
  write("other.h5", model::Variant::kSLTL, 4);
  auto manifest = [&](const std::string& text) {
    const std::string path = dir + "/ensemble.json";
    std::ofstream(path) << text;
    return path;
  };
  const model::ModelArtifact e =
      model::ReadModel(manifest(R"({"tempo_kind": "ensemble", "members": ["one.h5", "s2/two.h5"]})"));
  ASSERT_EQ(e.members.size(), 2u);
  EXPECT_EQ(e.member_files, (std::vector<std::string>{dir + "/one.h5", dir + "/s2/two.h5"}));
  EXPECT_EQ(e.spec.hidden, 4);  // the first member's fields
  EXPECT_EQ(e.members[1].spec.hidden, 6);
  EXPECT_TRUE(e.weights.empty());  // held once, by the members
  EXPECT_EQ(e.members[0].weights.at("fc.bias").data, one.weights.at("fc.bias").data);
  auto refused = [&](const std::string& text, const std::string& expected) {
    try {
      model::ReadModel(manifest(text));
      ADD_FAILURE() << "accepted " << text;
    } catch (const Error& err) {
      EXPECT_NE(std::string(err.what()).find(expected), std::string::npos) << err.what();
    }
  };
  refused(R"({"tempo_kind": "ensemble", "members": []})", "ensemble.json: /members: expected an array");
  refused(R"({"tempo_kind": "ensemble", "members": ["one.h5", "other.h5"]})",
          "/members/1: 'other.h5' differs from the first member in its variant SL-TL");
  refused(R"({"tempo_kind": "ensemble", "members": ["one.h5", "ensemble.json"]})",
          "an ensemble of ensembles");
  refused(R"({"tempo_kind": "ensemble", "members": ["one.h5", "missing.h5"]})", "missing.h5");
  refused(R"({"tempo_kind": "ensemble", "members": ["one.h5", 3]})",
          "/members/1: expected a model file's path");
  refused(R"({"tempo_kind": "model", "members": ["one.h5", "s2/two.h5"]})", "tempo_kind");
  refused(R"({"tempo_kind": "ensemble", "members": ["one.h5", "s2/two.h5"], "weights": [1]})", "weights");

  // A time map (a command calibration, scripts/fit_time_map.py), on one member or many.
  const model::ModelArtifact timed =
      model::ReadModel(manifest(R"({"tempo_kind": "ensemble", "members": ["one.h5"],
      "time_map": {"source": "a test", "tasks": {"A": {"command_s": [2, 4], "model_s": [3, 6]}}}})"));
  ASSERT_EQ(timed.members.size(), 1u);
  EXPECT_EQ(timed.time_map_source, "a test");
  EXPECT_EQ(timed.time_maps.at("A").model_s, (std::vector<double>{3, 6}));
  EXPECT_EQ(model::ModelCommand(timed, "A", 3.0), 4.5);
  const std::string map = R"({"tempo_kind": "ensemble", "members": ["one.h5"], "time_map": )";
  refused(map + R"({"source": "x", "tasks": {"A": {"command_s": [2, 2], "model_s": [3, 6]}}}})",
          "/time_map/tasks/A/command_s: knots must increase strictly, got 2.0 after 2.0");
  refused(map + R"({"source": "x", "tasks": {"A": {"command_s": [2, 4], "model_s": [6, 3]}}}})",
          "/time_map/tasks/A/model_s: knots must increase strictly");
  refused(map + R"({"source": "x", "tasks": {"A": {"command_s": [2, 4, 5], "model_s": [3, 6]}}}})",
          "/time_map/tasks/A/model_s: 2 knots where command_s has 3");
  refused(map + R"({"source": "x", "tasks": {"A": {"command_s": [2], "model_s": [3]}}}})",
          "/time_map/tasks/A/command_s");
  refused(map + R"({"source": "x", "tasks": {"A": {"command_s": [-1, 4], "model_s": [3, 6]}}}})",
          "command_s");
  refused(map + R"({"source": "x", "tasks": {"D": {"command_s": [2, 4], "model_s": [3, 6]}}}})",
          "/time_map/tasks/D: the members were not trained for task 'D'");
  refused(map + R"({"source": "x", "tasks": {"A": [2, 4]}}})", "/time_map/tasks/A: expected {");
  refused(map + R"({"source": "x", "tasks": {}}})", "/time_map/tasks: expected an object");
  refused(map + R"({"tasks": {"A": {"command_s": [2, 4], "model_s": [3, 6]}}}})", "/time_map/source");
  refused(map + R"({"source": "x", "tasks": {"A": {"command_s": [2, 4], "model_s": [3, 6], "x": 1}}}})",
          "/time_map/tasks/A/x");
  std::filesystem::remove_all(dir);
}

// The command a time map gives the model: linear between knots, the nearest knot's outside them, the
// command itself for a task without a map.
TEST(ModelArtifact, ATimeMapGivesTheModelTheCommandThatWritesTheTimeAskedFor) {
  model::ModelArtifact m;
  EXPECT_EQ(model::ModelCommand(m, "A", 7.0), 7.0);  // no map
  m.time_maps["A"] = {{1.5, 3.0, 11.0}, {1.0, 3.2, 12.5}};
  EXPECT_DOUBLE_EQ(model::ModelCommand(m, "A", 2.25), 2.1);
  EXPECT_DOUBLE_EQ(model::ModelCommand(m, "A", 3.0), 3.2);
  EXPECT_DOUBLE_EQ(model::ModelCommand(m, "A", 7.0), 3.2 + 0.5 * 9.3);
  EXPECT_EQ(model::ModelCommand(m, "A", 1.0), 1.0);    // faster than the fastest knot: the fastest
  EXPECT_EQ(model::ModelCommand(m, "A", 20.0), 12.5);  // slower than the slowest: the slowest
  EXPECT_EQ(model::ModelCommand(m, "B", 2.0), 2.0);    // no map for B
}

TEST(ModelArtifact, RefusesAModelThatDoesNotFitTheDataset) {
  torch::manual_seed(5);
  train::VariantLstm m(Spec(model::Variant::kSITL, 2, 4));
  const model::ModelArtifact a = ArtifactOf(m);
  data::Dataset d;
  d.input_names = a.input_names;
  d.target_names = a.target_names;
  d.tasks = a.tasks;
  model::CheckModelFitsDataset(a, "m.h5", d, "d.h5");  // fits
  std::swap(d.input_names[0], d.input_names[1]);
  d.input_names[0] = "replica/dq_radps/1";
  try {
    model::CheckModelFitsDataset(a, "m.h5", d, "d.h5");
    FAIL() << "another feature order was accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("m.h5: /input_names: feature order"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tempo
