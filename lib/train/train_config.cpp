#include "train/train_config.h"

namespace tempo::train {

void DescribeTrainConfig(Fields& f, TrainConfig& c) {
  f.Integer("layers", c.layers, Range::Closed(1, 64));
  f.Integer("hidden", c.hidden, Range::Closed(1, 4096));
  f.Integer("iterations", c.iterations, Range::Closed(1, 10000000));
  f.Integer("batch_size", c.batch_size, Range::Closed(1, 100000));
  f.Number("learning_rate", c.learning_rate, Range{0.0, 1.0, true});
  f.Integer("window_steps", c.window_steps, Range::Closed(0, 1000000));
  EnumChoice(f, "window_start", c.window_start,
             {{"beginning", WindowStart::kBeginning}, {"random", WindowStart::kRandom}});
  EnumChoice(f, "pad", c.pad, {{"hold", Pad::kHold}, {"mask", Pad::kMask}});
  f.Integer("validation_every", c.validation_every, Range::Closed(1, 10000000));
  f.Integer("checkpoint_every", c.checkpoint_every, Range::Closed(1, 10000000));
  f.Integer("snapshot_every", c.snapshot_every, Range::Closed(0, 10000000));
  int seed = static_cast<int>(c.seed);
  f.Integer("seed", seed, Range::Closed(0, 2147483647));
  c.seed = seed;
  f.Integer("threads", c.threads, Range::Closed(0, 256));
  EnumChoice(f, "lstm", c.lstm, {{"fused", LstmBackend::kFused}, {"libtorch", LstmBackend::kLibtorch}});
  f.Number("first_window_fraction", c.first_window_fraction, Range::Closed(0.0, 1.0));
  f.Number("input_noise", c.input_noise, Range::Closed(0.0, 1.0));
  f.Number("ema_decay", c.ema_decay, Range::Closed(0.0, 0.99999));
  f.Integer("chunk_steps", c.chunk_steps, Range::Closed(1, 100));
  f.Boolean("phase_input", c.phase_input);
}

TrainConfig ReadTrainConfig(JsonReader r, std::optional<model::Variant> variant_override) {
  TrainConfig c;
  std::string variant = model::VariantName(c.variant);
  r.ReadChoice("variant", variant, Need::kOptional, model::VariantNames());
  c.variant = variant_override ? *variant_override : *model::ParseVariant(variant);
  FieldReader fields(r);
  DescribeTrainConfig(fields, c);
  {  // written back only where a quantity has its own level (< 0: input_noise's)
    JsonReader by = r.Object("input_noise_by_quantity", Need::kOptional);
    by.Read("q_rad", c.input_noise_q, Need::kOptional, Range::Closed(0.0, 1.0));
    by.Read("dq_radps", c.input_noise_dq, Need::kOptional, Range::Closed(0.0, 1.0));
    by.Read("tau_res_Nm", c.input_noise_tau, Need::kOptional, Range::Closed(0.0, 1.0));
    by.Finish();
  }
  model::ModelSpec spec;
  spec.variant = c.variant;
  spec.layers = c.layers;
  if (const std::string problem = spec.Problem(); !problem.empty())
    r.Fail("layers",
           problem + (variant_override ? " (with --variant " + model::VariantName(c.variant) + ")" : ""));
  if (c.window_start == WindowStart::kRandom && c.window_steps == 0)
    r.Fail("window_start", "random windows need window_steps > 0 (0 means whole sequences)");
  if (c.first_window_fraction > 0.0 && c.window_start != WindowStart::kRandom)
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
  nlohmann::json j{{"variant", model::VariantName(c.variant)}, {"input_noise_by_quantity", by}};
  FieldWriter fields(j);
  TrainConfig copy = c;
  DescribeTrainConfig(fields, copy);
  return j;
}

}  // namespace tempo::train
