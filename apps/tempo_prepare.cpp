// tempo-prepare: a recording (1 kHz logs) into a dataset of model-rate training sequences
// (lib/prepare/prepare.h, schemas/dataset.md).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "core/tool_main.h"
#include "core/version.h"
#include "prepare/stage.h"

int main(int argc, char** argv) {
  std::string config_file = tempo::DataDir() + "/configs/prepare.json", out;
  std::vector<std::string> in;
  return tempo::ToolMain(
      argc, argv, "tempo-prepare",
      "Turns one or more recordings into a training set: trims the idle time, downsamples the 1 kHz logs to "
      "the model rate at several phase offsets, pairs the replica's response with the primary's one "
      "look-ahead later, splits by demonstration into training and validation, and computes the min-max "
      "normalisation on the training split. Several --in files (e.g. the imported logs of each task and "
      "speed) make one dataset. A JSON summary on stdout.",
      [&](CLI::App& app) {
        app.add_option("--config", config_file, "prepare config (schemas/prepare.schema.json)")
            ->capture_default_str();
        app.add_option("--in", in,
                       "input recordings (HDF5, from tempo-record or tempo-record import); one or more")
            ->required();
        app.add_option("--out", out, "output dataset (HDF5)")->required();
        app.callback([&] {
          for (size_t k = 0; k < in.size(); ++k)
            if (std::find(in.begin(), in.begin() + static_cast<std::ptrdiff_t>(k), in[k]) !=
                in.begin() + static_cast<std::ptrdiff_t>(k))
              throw CLI::ValidationError("--in", in[k] + " is given twice");
        });
      },
      [&] {
        std::cout << tempo::prepare::RunPrepareStage({config_file, in, out}).dump(2) << "\n";
        return 0;
      });
}
