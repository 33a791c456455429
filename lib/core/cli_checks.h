// Command-line checks the tools share, beside CLI11's own.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <sstream>
#include <string>

namespace tempo {

// A finite number in [min, max]. CLI11's Range lets "nan" through (every comparison with NaN is false),
// and a NaN completion time or hand stiffness then reaches the simulation.
inline CLI::Validator FiniteRange(double min, double max) {
  std::ostringstream description;
  description << "FLOAT in [" << min << " - " << max << "]";
  return CLI::Validator(
      [min, max](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value)) return "Value " + text + " is not a number";
        if (!std::isfinite(value) || value < min || value > max) {
          std::ostringstream s;
          s << "Value " << text << " not in range [" << min << " - " << max << "]";
          return s.str();
        }
        return "";
      },
      description.str());
}

}  // namespace tempo
