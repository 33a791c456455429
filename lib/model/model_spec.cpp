#include "model/model_spec.h"

#include <algorithm>

namespace tempo::model {

const std::vector<std::string>& VariantNames() {
  static const std::vector<std::string> names{"SI-TI", "SL-TL", "SI-TL", "SL-TI"};
  return names;
}

std::string VariantName(Variant v) { return VariantNames()[static_cast<size_t>(v)]; }

std::optional<Variant> ParseVariant(const std::string& name) {
  const auto& names = VariantNames();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) return std::nullopt;
  return static_cast<Variant>(it - names.begin());
}

int ModelSpec::layer_input_size(int l) const {
  if (l == 0) return first_input_size();
  if (split() && l == layers - 1) return hidden + late_command_size();
  return hidden;
}

std::string ModelSpec::Problem() const {
  if (layers < 1 || hidden < 1 || response_features < 1 || output_features < 1 || tasks < 1 ||
      chunk_steps < 1)
    return "model sizes must be positive (layers " + std::to_string(layers) + ", hidden " +
           std::to_string(hidden) + ", chunk_steps " + std::to_string(chunk_steps) + ")";
  if (split() && layers < 2)
    return "variant " + VariantName(variant) +
           " feeds commands into the last LSTM layer and needs at least 2 layers, got " +
           std::to_string(layers);
  return "";
}

}  // namespace tempo::model
