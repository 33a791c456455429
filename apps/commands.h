// A tool's subcommand in a file of its own (in the manner of COLMAP's exe/): its options declared on `sub`,
// bound to values it owns, and what runs when it was the one given. The tool's main adds each and runs the
// parsed one.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace tempo {

struct Command {
  CLI::App* sub = nullptr;
  std::function<int()> run;
};

// tempo-run's; `config_file` is the tool's --config (the main's, read when the command runs).
Command AddPlaybackCommand(CLI::App& app, const std::string& config_file);
Command AddCorrectCommand(CLI::App& app, const std::string& config_file);
// tempo-evaluate's.
Command AddMergeCommand(CLI::App& app);
Command AddJudgeCommand(CLI::App& app);
Command AddOfflineCommand(CLI::App& app);
// A grid's tables (Table II and completion times) on stdout; nothing for a null aggregate (a shard).
void PrintTables(const nlohmann::json& aggregate);

}  // namespace tempo
