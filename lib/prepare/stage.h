// tempo-prepare as a library call (apps/tempo_prepare.cpp is its command line): the recordings read, checked
// to be distinct files (one recording under two names would put its demonstrations in both splits), the
// dataset prepared (prepare.h) and written atomically with what made it; returns the JSON summary.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace tempo::prepare {

struct PrepareJob {
  std::string config_file;
  std::vector<std::string> in;  // recordings, one or more
  std::string out;
};
nlohmann::json RunPrepareStage(const PrepareJob& job);

}  // namespace tempo::prepare
