// A libtorch module as a model artifact with unit normalisation and placeholder feature names: for tests
// and benchmarks of the engine against libtorch (tests/test_model.cpp, bench/bench_model.cpp). Includes
// torch.
#pragma once

#include "model/artifact.h"
#include "train/lstm_module.h"

namespace tempo {

inline model::ModelArtifact ArtifactOf(train::VariantLstm& module) {
  model::ModelArtifact a;
  a.spec = module->spec();
  a.weights = train::ExportWeights(module);
  a.input_names.assign(9, "x");
  a.target_names.assign(9, "y");
  a.tasks = {"A", "B", "C"};
  a.normalisation.input_min.assign(9, 0.0);
  a.normalisation.input_max.assign(9, 1.0);
  a.normalisation.target_min.assign(9, 0.0);
  a.normalisation.target_max.assign(9, 1.0);
  return a;
}

}  // namespace tempo
