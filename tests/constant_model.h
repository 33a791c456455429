// Test models with a known output: zero LSTM weights, so the prediction is the fully connected layer's bias,
// a constant command chosen by the test (tests/test_rollout.cpp, tests/test_grid.cpp).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "model/artifact.h"
#include "record/recorder.h"
#include "run/rollout.h"
#include "sim/sim_config.h"

namespace tempo {

// The start pose of `task` under the run config, at rest.
inline Eigen::Vector3d StartOf(const run::RunConfig& c, const std::string& task) {
  const robot::RobotModel truth(sim::LoadRobotOf(c.record.sim));
  return record::StartPose(c.record, truth, writing::LoadLetter(c.record.letters_dir, task));
}

// A model whose prediction is always `command` (q, dq, tau of the primary), in units.
inline model::ModelArtifact ConstantModel(const std::array<double, 9>& command) {
  model::ModelArtifact m;
  m.spec.variant = model::Variant::kSITI;
  m.spec.layers = 1;
  m.spec.hidden = 2;
  for (const auto& [name, shape] : model::ExpectedWeights(m.spec)) {
    model::Tensor t;
    t.shape = shape;
    t.data.assign(static_cast<size_t>(t.rows() * t.cols()), 0.0f);
    m.weights[name] = t;
  }
  m.weights["fc.bias"].data.assign(9, 0.5f);  // the middle of [0, 1]
  m.input_names = data::ResponseFeatureNames("replica");
  m.target_names = data::ResponseFeatureNames("primary");
  m.tasks = {"A", "B", "C"};
  m.normalisation.input_min.assign(9, -1.0);
  m.normalisation.input_max.assign(9, 1.0);
  for (double v : command) {
    m.normalisation.target_min.push_back(v - 1.0);
    m.normalisation.target_max.push_back(v + 1.0);
  }
  m.normalisation.time_min_s = 2.0;
  m.normalisation.time_max_s = 10.0;
  return m;
}

// Holding still at `q`: zero velocity and torque.
inline std::array<double, 9> Hold(const Eigen::Vector3d& q) { return {q[0], q[1], q[2], 0, 0, 0, 0, 0, 0}; }

}  // namespace tempo
