// tempo-prepare: a recording (1 kHz logs) into a dataset of model-rate training sequences
// (lib/prepare/prepare.h, schemas/dataset.md).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/sha256.h"
#include "core/tool_main.h"
#include "core/version.h"
#include "prepare/prepare.h"

int main(int argc, char** argv) {
  std::string config_file = tempo::DataDir() + "/configs/prepare.json", out;
  std::vector<std::string> in;
  return tempo::ToolMain(
      argc, argv, "tempo-prepare",
      "Turns one or more recordings into a training set: trims the idle time, downsamples the 1 kHz logs to "
      "the model "
      "rate at "
      "several phase offsets, pairs the replica's response with the primary's one look-ahead later, splits "
      "by "
      "demonstration into training and validation, and computes the min-max normalisation on the training "
      "split. "
      "Several --in files (e.g. the imported logs of each task and speed) make one dataset. "
      "A JSON summary on stdout.",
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
        std::vector<std::pair<std::string, std::string>> inputs_named{{"--config", config_file}};
        for (const std::string& f : in) inputs_named.push_back({"--in", f});
        tempo::CheckOutputIsNoInput("--out", out, inputs_named);
        const tempo::prepare::PrepareConfig config = tempo::prepare::LoadPrepareConfig(config_file);
        std::vector<tempo::data::Recording> recordings;
        for (const std::string& f : in) recordings.push_back(tempo::data::ReadRecording(f));
        // The same recording under two names (a copy, another spelling of the path) would put its
        // demonstrations in both splits.
        const std::vector<std::string> sha256 = tempo::DistinctFiles(in);
        tempo::CheckCanCreate(out);
        std::vector<tempo::prepare::PrepareInput> inputs;
        size_t demonstrations = 0;
        for (size_t k = 0; k < in.size(); ++k) {
          inputs.push_back({&recordings[k], in[k]});
          demonstrations += recordings[k].demos.size();
        }
        tempo::data::Dataset dataset = tempo::prepare::Prepare(inputs, config);
        dataset.config_json = nlohmann::json{{"tool", "tempo-prepare"},
                                             {"config_file", config_file},
                                             {"config", tempo::prepare::PrepareConfigToJson(config)}}
                                  .dump();
        dataset.inputs.clear();
        for (size_t k = 0; k < in.size(); ++k) dataset.inputs.push_back(in[k] + " " + sha256[k]);
        dataset.inputs.push_back(tempo::HashedInput(config_file));
        tempo::data::WriteDataset(out, dataset);
        int64_t steps = 0, longest = 0;
        for (const auto& s : dataset.sequences) {
          steps += s.length();
          longest = std::max<int64_t>(longest, s.length());
        }
        std::cout << nlohmann::json{{"out", out},
                                    {"demonstrations", demonstrations},
                                    {"sequences", dataset.sequences.size()},
                                    {"training_sequences", dataset.CountSplit(false)},
                                    {"validation_sequences", dataset.CountSplit(true)},
                                    {"model_steps", steps},
                                    {"longest_sequence_steps", longest},
                                    {"model_hz", dataset.rates.model_hz},
                                    {"lookahead_s", dataset.rates.lookahead_s()},
                                    {"rate_reference_s", dataset.rates.rate_reference_s}}
                         .dump(2)
                  << "\n";
        return 0;
      });
}
