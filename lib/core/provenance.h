// What made a file: the `config_json` and `inputs` every recording, dataset and model carries. `made_by` is
// the tool with the config and options it ran with (and its summary); `inputs` each file it read, as
// "<name> <sha256>" (HashedInput).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/sha256.h"

namespace tempo {

struct Provenance {
  nlohmann::json made_by;
  std::vector<std::string> inputs;

  // {"tool": tool} and the settings' keys.
  Provenance(const std::string& tool, nlohmann::json settings) : made_by(std::move(settings)) {
    made_by["tool"] = tool;
  }
  // A file read, hashed where it is read (`path`; by default the name itself).
  Provenance& Read(const std::string& name, const std::string& path = "") {
    inputs.push_back(HashedInput(name, path));
    return *this;
  }
  // Onto a data::Recording or data::Dataset (their config_json and inputs).
  template <class File>
  void StampOn(File& file) const {
    file.config_json = made_by.dump();
    file.inputs = inputs;
  }
};

}  // namespace tempo
