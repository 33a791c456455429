#include "prepare/stage.h"

#include <algorithm>

#include "core/atomic_file.h"
#include "core/provenance.h"
#include "prepare/prepare.h"

namespace tempo::prepare {

nlohmann::json RunPrepareStage(const PrepareJob& job) {
  std::vector<std::pair<std::string, std::string>> inputs_named{{"--config", job.config_file}};
  for (const std::string& f : job.in) inputs_named.push_back({"--in", f});
  CheckOutputIsNoInput("--out", job.out, inputs_named);
  const PrepareConfig config = LoadPrepareConfig(job.config_file);
  std::vector<data::Recording> recordings;
  for (const std::string& f : job.in) recordings.push_back(data::ReadRecording(f));
  const std::vector<std::string> sha256 = DistinctFiles(job.in);
  CheckCanCreate(job.out);
  std::vector<PrepareInput> inputs;
  size_t demonstrations = 0;
  for (size_t k = 0; k < job.in.size(); ++k) {
    inputs.push_back({&recordings[k], job.in[k]});
    demonstrations += recordings[k].demos.size();
  }
  data::Dataset dataset = Prepare(inputs, config);
  Provenance made("tempo-prepare",
                  {{"config_file", job.config_file}, {"config", PrepareConfigToJson(config)}});
  for (size_t k = 0; k < job.in.size(); ++k) made.inputs.push_back(job.in[k] + " " + sha256[k]);
  made.Read(job.config_file).StampOn(dataset);
  data::WriteDataset(job.out, dataset);
  int64_t steps = 0, longest = 0;
  for (const auto& s : dataset.sequences) {
    steps += s.length();
    longest = std::max<int64_t>(longest, s.length());
  }
  return {{"out", job.out},
          {"demonstrations", demonstrations},
          {"sequences", dataset.sequences.size()},
          {"training_sequences", dataset.CountSplit(false)},
          {"validation_sequences", dataset.CountSplit(true)},
          {"model_steps", steps},
          {"longest_sequence_steps", longest},
          {"model_hz", dataset.rates.model_hz},
          {"lookahead_s", dataset.rates.lookahead_s()},
          {"rate_reference_s", dataset.rates.rate_reference_s}};
}

}  // namespace tempo::prepare
