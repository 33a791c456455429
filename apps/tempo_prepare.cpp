// tempo-prepare: a recording (1 kHz logs) into a dataset of model-rate training sequences
// (lib/prepare/prepare.h, schemas/dataset.md).
#include <CLI/CLI.hpp>
#include <iostream>

#include "core/atomic_file.h"
#include "core/sha256.h"
#include "core/tool_main.h"
#include "core/version.h"
#include "prepare/prepare.h"

int main(int argc, char** argv) {
  std::string config_file = tempo::DataDir() + "/configs/prepare.json", in, out;
  return tempo::ToolMain(
      argc, argv, "tempo-prepare",
      "Turns a recording into a training set: trims the idle time, downsamples the 1 kHz logs to the model "
      "rate at "
      "several phase offsets, pairs the replica's response with the primary's one look-ahead later, splits "
      "by "
      "demonstration into training and validation, and computes the min-max normalisation on the training "
      "split. "
      "A JSON summary on stdout.",
      [&](CLI::App& app) {
        app.add_option("--config", config_file, "prepare config (schemas/prepare.schema.json)")
            ->capture_default_str();
        app.add_option("--in", in, "input recording (HDF5, from tempo-record)")->required();
        app.add_option("--out", out, "output dataset (HDF5)")->required();
      },
      [&] {
        const tempo::prepare::PrepareConfig config = tempo::prepare::LoadPrepareConfig(config_file);
        const tempo::data::Recording recording = tempo::data::ReadRecording(in);
        tempo::CheckCanCreate(out);
        tempo::data::Dataset dataset = tempo::prepare::Prepare(recording, config, in);
        dataset.config_json = nlohmann::json{{"tool", "tempo-prepare"},
                                             {"config_file", config_file},
                                             {"config", tempo::prepare::PrepareConfigToJson(config)}}
                                  .dump();
        dataset.inputs = {in + " " + tempo::Sha256OfFile(in),
                          config_file + " " + tempo::Sha256OfFile(config_file)};
        tempo::data::WriteDataset(out, dataset);
        int64_t steps = 0, longest = 0;
        for (const auto& s : dataset.sequences) {
          steps += s.length();
          longest = std::max<int64_t>(longest, s.length());
        }
        std::cout << nlohmann::json{{"out", out},
                                    {"demonstrations", recording.demos.size()},
                                    {"sequences", dataset.sequences.size()},
                                    {"training_sequences", dataset.CountSplit(false)},
                                    {"validation_sequences", dataset.CountSplit(true)},
                                    {"model_steps", steps},
                                    {"longest_sequence_steps", longest},
                                    {"model_hz", dataset.rates.model_hz},
                                    {"lookahead_s", dataset.rates.lookahead_s()}}
                         .dump(2)
                  << "\n";
        return 0;
      });
}
