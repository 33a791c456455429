#include "train/train_config.h"

namespace tempo::train {

TrainConfig ReadTrainConfig(JsonReader r, std::optional<model::Variant> variant_override) {
  TrainConfig c;
  std::string variant = model::VariantName(c.variant);
  r.ReadChoice("variant", variant, Need::kOptional, model::VariantNames());
  c.variant = variant_override ? *variant_override : *model::ParseVariant(variant);
  r.Read("layers", c.layers, Need::kOptional, Range::Closed(1, 64));
  r.Read("hidden", c.hidden, Need::kOptional, Range::Closed(1, 4096));
  r.Read("iterations", c.iterations, Need::kOptional, Range::Closed(1, 10000000));
  r.Read("batch_size", c.batch_size, Need::kOptional, Range::Closed(1, 100000));
  r.Read("learning_rate", c.learning_rate, Need::kOptional, Range{0.0, 1.0, true});
  r.Read("window_steps", c.window_steps, Need::kOptional, Range::Closed(0, 1000000));
  r.ReadChoice("window_start", c.window_start, Need::kOptional, {"beginning", "random"});
  r.ReadChoice("pad", c.pad, Need::kOptional, {"hold", "mask"});
  r.Read("validation_every", c.validation_every, Need::kOptional, Range::Closed(1, 10000000));
  r.Read("checkpoint_every", c.checkpoint_every, Need::kOptional, Range::Closed(1, 10000000));
  r.Read("snapshot_every", c.snapshot_every, Need::kOptional, Range::Closed(0, 10000000));
  int seed = static_cast<int>(c.seed);
  r.Read("seed", seed, Need::kOptional, Range::Closed(0, 2147483647));
  c.seed = seed;
  r.Read("threads", c.threads, Need::kOptional, Range::Closed(0, 256));
  r.ReadChoice("lstm", c.lstm, Need::kOptional, {"fused", "libtorch"});
  r.Read("first_window_fraction", c.first_window_fraction, Need::kOptional, Range::Closed(0.0, 1.0));
  r.Read("input_noise", c.input_noise, Need::kOptional, Range::Closed(0.0, 1.0));
  r.Read("ema_decay", c.ema_decay, Need::kOptional, Range::Closed(0.0, 0.99999));
  {
    JsonReader by = r.Object("input_noise_by_quantity", Need::kOptional);
    by.Read("q_rad", c.input_noise_q, Need::kOptional, Range::Closed(0.0, 1.0));
    by.Read("dq_radps", c.input_noise_dq, Need::kOptional, Range::Closed(0.0, 1.0));
    by.Read("tau_res_Nm", c.input_noise_tau, Need::kOptional, Range::Closed(0.0, 1.0));
    by.Finish();
  }
  r.Read("chunk_steps", c.chunk_steps, Need::kOptional, Range::Closed(1, 100));
  r.Read("phase_input", c.phase_input, Need::kOptional);
  model::ModelSpec spec;
  spec.variant = c.variant;
  spec.layers = c.layers;
  if (const std::string problem = spec.Problem(); !problem.empty())
    r.Fail("layers",
           problem + (variant_override ? " (with --variant " + model::VariantName(c.variant) + ")" : ""));
  if (c.window_start == "random" && c.window_steps == 0)
    r.Fail("window_start", "random windows need window_steps > 0 (0 means whole sequences)");
  if (c.first_window_fraction > 0.0 && c.window_start != "random")
    r.Fail("first_window_fraction", "is a share of random windows (window_start \"random\")");
  r.Finish();
  return c;
}

TrainConfig LoadTrainConfig(const std::string& file, std::optional<model::Variant> variant) {
  const nlohmann::json j = JsonReader::ParseFile(file);
  return ReadTrainConfig(JsonReader(j, file), variant);
}

nlohmann::json TrainConfigToJson(const TrainConfig& c) {
  nlohmann::json by = nlohmann::json::object();  // the quantities set apart only
  for (const auto& [key, v] : {std::pair{"q_rad", c.input_noise_q}, std::pair{"dq_radps", c.input_noise_dq},
                               std::pair{"tau_res_Nm", c.input_noise_tau}})
    if (v >= 0.0) by[key] = v;
  return {{"variant", model::VariantName(c.variant)},
          {"layers", c.layers},
          {"hidden", c.hidden},
          {"iterations", c.iterations},
          {"batch_size", c.batch_size},
          {"learning_rate", c.learning_rate},
          {"window_steps", c.window_steps},
          {"window_start", c.window_start},
          {"pad", c.pad},
          {"validation_every", c.validation_every},
          {"checkpoint_every", c.checkpoint_every},
          {"snapshot_every", c.snapshot_every},
          {"seed", c.seed},
          {"threads", c.threads},
          {"lstm", c.lstm},
          {"first_window_fraction", c.first_window_fraction},
          {"input_noise", c.input_noise},
          {"input_noise_by_quantity", by},
          {"chunk_steps", c.chunk_steps},
          {"phase_input", c.phase_input},
          {"ema_decay", c.ema_decay}};
}

}  // namespace tempo::train
